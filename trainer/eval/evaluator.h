// The depth evaluator: Eigen's protocol (REFERENCE §3) over a split of a KITTI-layout
// dataset, for a DepthEstimator (scat-eval, the trainer's validation) or for the
// "median depth everywhere" baseline.
//
// One loop serves every predictor: a DisparityFn maps a batch of images to disparity maps
// (depth = 1 / disparity) and an ImageFn supplies each entry's image (the raw frame, a
// corrupted one, a KITTI-C file). Per image the disparity is resized to the ground truth,
// masked and cropped, median-scaled and clamped by metrics::EvaluateDisparity; the result is
// the unweighted mean over images (Monodepth2's `errors.mean(0)`).
//
// Thread-safety: EvaluateWith may be called concurrently when the functions it is given
// may; it loads each batch's images and ground truth on `options.threads` threads and calls
// `predict` from the calling thread only. EvaluationResult is a plain value.
#pragma once

#include <opencv2/core.hpp>

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/estimator/depth_estimator.h"
#include "core/kitti/split.h"
#include "core/metrics/depth_errors.h"
#include "core/util/status.h"
#include "trainer/eval/ground_truth.h"

namespace scat::eval {

// Disparity maps (CV_32FC1, depth = 1 / disparity, any size) for 8-bit BGR images, one per
// image, in order.
using DisparityFn = std::function<StatusOr<std::vector<cv::Mat>>(const std::vector<cv::Mat>& bgr_images)>;
// The 8-bit BGR image to evaluate for a split entry.
using ImageFn = std::function<StatusOr<cv::Mat>(const kitti::SplitEntry& entry)>;

struct EvaluationOptions {
  // Ground truth. Default: kAnnotated (TinyCity's and data_depth_annotated's PNGs).
  GtSource gt = GtSource::kAnnotated;
  // Mask, crop, median scaling and clamping. Default: Eigen's (1e-3..80 m, crop, median).
  metrics::EigenEvalOptions eigen;
  // Images per predict call. Default: 8.
  int batch_size = 8;
  // Evaluate at most this many entries, evenly spaced over the split (i * n / max_images),
  // so a validation subset covers every drive. Default: 0 (all).
  int max_images = 0;
  // Threads loading images and ground truth (0 = hardware concurrency). Default: 0.
  int threads = 0;
  // Called after each batch with (images done, images total). Default: none.
  std::function<void(int, int)> progress;
};

struct ImageErrors {
  kitti::SplitEntry entry;
  metrics::DepthErrors errors;
  // Over ground truth below eigen.near_max_depth; valid when near_pixels > 0.
  metrics::DepthErrors near;
  int near_pixels = 0;
  // median(gt) / median(pred) before scaling.
  double scale = 0;
};

// Mean and spread over images of the median scale factor (median gt / median prediction).
struct ScaleStats {
  double mean = 0, stddev = 0, min = 0, max = 0;
  // stddev / mean: how much one global factor would miss per image.
  double cv = 0;
};

struct EvaluationResult {
  // Mean over images of the per-image errors.
  metrics::DepthErrors mean;
  // Mean of the near-range errors over the images that have near pixels (near_images of
  // them; 0 when the range is off or no image has any).
  metrics::DepthErrors near_mean;
  int near_images = 0;
  double near_max_depth = 0;
  ScaleStats scale;
  // In split order.
  std::vector<ImageErrors> per_image;
  int num_images = 0;
  // Wall-clock seconds the evaluation took (loading, prediction, metrics).
  double seconds = 0;

  // Exactly {abs_rel, sq_rel, rmse, rmse_log, a1, a2, a3} of `mean`.
  nlohmann::json ToJson() const;
  // {"near": {max_depth_m, images, errors...}, "scale": {mean, std, min, max, cv}}.
  nlohmann::json RangesToJson() const;
  // A one-row Markdown table (ErrorsMarkdownTable) named `name`, plus a near-range row
  // "name, gt < N m" when there is one.
  std::string ToMarkdown(const std::string& name = "model") const;
};

// Population mean, standard deviation, range and cv of per-image scale factors.
ScaleStats SummariseScales(const std::vector<double>& scales);

// {abs_rel, sq_rel, rmse, rmse_log, a1, a2, a3}.
nlohmann::json ErrorsToJson(const metrics::DepthErrors& e);
// INVALID_ARGUMENT naming a missing or non-numeric key.
StatusOr<metrics::DepthErrors> ErrorsFromJson(const nlohmann::json& j);
// | | abs_rel | sq_rel | rmse | rmse_log | δ<1.25 | δ<1.25² | δ<1.25³ | with 3 decimals
// (Monodepth2's print), one row per (name, errors).
std::string ErrorsMarkdownTable(const std::vector<std::pair<std::string, metrics::DepthErrors>>& rows);

// The estimator's 1 / depth at the image size. REQUIRES: `estimator` outlives the function.
DisparityFn EstimatorDisparity(const DepthEstimator& estimator);
// Disparity 1 (depth 1 m) everywhere: with median scaling the prediction becomes median(gt).
DisparityFn ConstantDisparity();
// kitti::ImagePath under `data_root`; NOT_FOUND naming the path when missing.
ImageFn RawImages(const std::string& data_root);

// The entries evaluated for `options.max_images` (all, or evenly spaced).
std::vector<kitti::SplitEntry> SelectEntries(const std::vector<kitti::SplitEntry>& entries, int max_images);

// The loop. INVALID_ARGUMENT for an empty split, a batch size < 1, a predictor returning the
// wrong number of maps, or an image whose ground truth has no valid pixel in the mask (named);
// NOT_FOUND naming a missing image or ground-truth file.
StatusOr<EvaluationResult> EvaluateWith(const DisparityFn& predict, const ImageFn& images,
                                        const std::string& data_root,
                                        const std::vector<kitti::SplitEntry>& entries,
                                        const EvaluationOptions& options = {});

// EvaluateWith(EstimatorDisparity(estimator), RawImages(data_root), ...).
StatusOr<EvaluationResult> EvaluateDepth(const DepthEstimator& estimator, const std::string& data_root,
                                         const std::vector<kitti::SplitEntry>& entries,
                                         const EvaluationOptions& options = {});

// The median baseline: EvaluateWith(ConstantDisparity(), RawImages(data_root), ...).
StatusOr<EvaluationResult> EvaluateMedianBaseline(const std::string& data_root,
                                                  const std::vector<kitti::SplitEntry>& entries,
                                                  const EvaluationOptions& options = {});

}  // namespace scat::eval
