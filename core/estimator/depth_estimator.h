// DepthEstimator: camera image in, metric (or relative) depth out.
//
// Policy:
//  - Input: 8-bit, 3-channel images of any size, BGR (OpenCV's order) or RGB, as declared.
//  - Each image is resized to the network input size (INTER_AREA when shrinking, INTER_CUBIC
//    when enlarging). That size is the checkpoint's, or options.input_width/height (the
//    network is fully convolutional); a side that is not a multiple of 32 is rounded to the
//    nearest multiple, and to at least 64, since the encoder halves the resolution five times
//    and the decoder reflection-pads every level. The chosen size is input_width()/height().
//  - The sigmoid disparity is upsampled bilinearly to the input's own size; depth is
//    depth_scale / (min_disp + (max_disp − min_disp)·disp) at that size (REFERENCE §2),
//    depth_scale from the checkpoint metadata (1.0 = relative depth).
//  - The network runs under torch::InferenceMode on the configured device.
//
// Thread-safety: Estimate() and EstimateBatch() may be called concurrently.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "core/estimator/depth_model.h"
#include "core/io/env.h"
#include "core/util/status.h"

namespace scat {

enum class PixelOrder { kBgr, kRgb };

struct DepthEstimatorOptions {
  // "cpu", "cuda", "cuda:N". Default: "cpu".
  std::string device = "cpu";
  // Use the fast inference path (see InferenceDepthNet). Default: true.
  bool fast_path = true;
  // Arithmetic of the fast path: "fp32", "bf16" (CPUs with native bfloat16 only: AVX-512
  // BF16 or AMX-BF16, detected at run time) or "auto" (bf16 where the CPU has it).
  // bf16 changes abs_rel by under 1 % relative on real frames (tests/trainer/eval/precision_test.cc).
  // Default: "fp32".
  std::string precision = "fp32";
  // Images per forward in EstimateBatch. Default: 8.
  int max_batch = 8;
  // Flip averaging (flip_averaged_model.h): each image and its mirror in one forward, the
  // disparities blended; twice the work. Default: false.
  bool flip_average = false;
  // Network input size; 0 takes the checkpoint's (the size it was trained at). Default: 0.
  int input_width = 0;
  int input_height = 0;
  // What the checkpoint is read through (never null). Default: Env::Default(), the real
  // file system.
  Env* env = Env::Default();
};

struct DepthResult {
  cv::Mat depth;      // CV_32FC1 at the input size; metres × depth_scale convention
  cv::Mat disparity;  // CV_32FC1 sigmoid disparity in (0, 1) at the input size
};

class DepthEstimator {
 public:
  // Loads a .ckpt. Errors as LoadModel, ParseDevice and ParsePrecision; INVALID_ARGUMENT for
  // bf16 without the CPU fast path.
  static StatusOr<std::unique_ptr<DepthEstimator>> Create(const std::string& checkpoint_path,
                                                          const DepthEstimatorOptions& options = {});
  // Uses an existing model (tests, the server's model manager).
  static StatusOr<std::unique_ptr<DepthEstimator>> Create(std::shared_ptr<const DepthModel> model,
                                                          const DepthEstimatorOptions& options = {});

  // INVALID_ARGUMENT for an empty image or one that is not 8-bit with 3 channels.
  StatusOr<DepthResult> Estimate(const cv::Mat& image, PixelOrder order = PixelOrder::kBgr) const;
  StatusOr<std::vector<DepthResult>> EstimateBatch(const std::vector<cv::Mat>& images,
                                                   PixelOrder order = PixelOrder::kBgr) const;

  // The stages below never throw: LibTorch and OpenCV exceptions (std::bad_alloc included)
  // are caught where they are raised and come back as INTERNAL naming the stage, so a
  // caller on any thread (the server's stream writers, its probe) cannot be taken down by one.
  //
  // The float32 (B, 3, H, W) RGB [0, 1] model input for `images` (exposed for the batcher).
  StatusOr<torch::Tensor> Preprocess(const std::vector<cv::Mat>& images, PixelOrder order) const;
  // One (1, h, w) disparity of the model → depth and disparity at width x height (bilinear;
  // skipped at the network size), with the checkpoint's range and depth scale (exposed for
  // the batcher's callers). Runs under InferenceMode. INTERNAL for a disparity that is not
  // one (1, h, w) or (h, w) float map, or for any exception on the way.
  StatusOr<DepthResult> Postprocess(const torch::Tensor& disp, int width, int height) const;

  const DepthModel& model() const { return *model_; }
  int input_width() const { return width_; }
  int input_height() const { return height_; }
  const CheckpointMetadata& metadata() const { return model_->metadata(); }
  Precision precision() const { return model_->precision(); }

 private:
  DepthEstimator(std::shared_ptr<const DepthModel> model, DepthEstimatorOptions options);
  // The stages' bodies; their public wrappers turn exceptions into Status.
  StatusOr<torch::Tensor> PreprocessOrThrow(const std::vector<cv::Mat>& images, PixelOrder order) const;
  DepthResult PostprocessOrThrow(const torch::Tensor& disp, int width, int height) const;

  std::shared_ptr<const DepthModel> model_;
  DepthEstimatorOptions options_;
  int width_, height_;
};

// Nearest multiple of 32, at least 64.
int RoundToNetworkSide(int v);

}  // namespace scat
