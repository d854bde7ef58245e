// Eigen-split depth errors (REFERENCE section 3, Monodepth2's `compute_errors`): abs_rel,
// sq_rel, rmse, rmse_log and the delta < 1.25^n accuracies, with the KITTI valid-depth mask,
// the Eigen crop and per-image median scaling.
//
// Thread-safety: pure functions.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "core/util/status.h"

namespace scat::metrics {

struct DepthErrors {
  double abs_rel = 0, sq_rel = 0, rmse = 0, rmse_log = 0, a1 = 0, a2 = 0, a3 = 0;
};

struct EigenEvalOptions {
  // Ground truth outside (min_depth, max_depth) is ignored and predictions are clamped to it.
  // Default: 1e-3.
  double min_depth = 1e-3;
  // Default: 80 (metres).
  double max_depth = 80;
  // Evaluate only rows [0.40810811 h, 0.99189189 h) and cols [0.03594771 w, 0.96405229 w).
  // Default: true.
  bool eigen_crop = true;
  // Multiply predictions by median(gt) / median(pred) per image (monocular models).
  // Default: true.
  bool median_scaling = true;
  // The near range: errors are also reported over the pixels whose ground truth is below
  // this depth (metres), with the same scaling as the whole image; where obstacles are.
  // 0 = off. Default: 15.
  double near_max_depth = 15;
};

// One image's errors: over every valid pixel, over the near range, and the scale.
struct ImageDepthErrors {
  DepthErrors all;
  // Valid only when near_pixels > 0.
  DepthErrors near;
  int near_pixels = 0;
  // median(gt) / median(pred) over the valid pixels before any scaling: the factor median
  // scaling applies, and how far a metric prediction is from metres.
  double scale = 0;
};

// Errors between matched positive depths (no masking, scaling or clamping).
// INVALID_ARGUMENT when empty or of different lengths.
StatusOr<DepthErrors> ComputeDepthErrors(const std::vector<double>& gt, const std::vector<double>& pred);

// One image: `gt` is CV_32F metres (0 = invalid), `disparity` CV_32F at any size (resized
// bilinearly to gt's size; depth = 1 / disparity). INVALID_ARGUMENT for empty/mistyped inputs
// or when no ground-truth pixel survives the mask.
StatusOr<DepthErrors> EvaluateDisparity(const cv::Mat& gt, const cv::Mat& disparity,
                                        const EigenEvalOptions& options = {});
// The same with the near range and the scale.
StatusOr<ImageDepthErrors> EvaluateDisparityRanges(const cv::Mat& gt, const cv::Mat& disparity,
                                                   const EigenEvalOptions& options = {});

// Mean of per-image errors. INVALID_ARGUMENT when empty.
StatusOr<DepthErrors> MeanErrors(const std::vector<DepthErrors>& per_image);

}  // namespace scat::metrics
