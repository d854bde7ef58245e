// DepthEngine: one frame through the serving path — preprocess in the caller's thread,
// the batcher's forward pass, then upsampling and depth conversion in the caller's thread.
//
// It is DepthEstimator::EstimateBatch cut at the batcher: the same Preprocess and Predict,
// and the same postprocessing (bilinear upsampling of the disparity, DispToDepth x
// depth_scale), at the frame's size times an optional scale.
//
// Thread-safety: all methods may be called concurrently. The engine does not own the model
// manager or the batcher; both must outlive it.
#pragma once

#include <opencv2/core.hpp>

#include <future>
#include <memory>

#include "core/estimator/depth_estimator.h"
#include "server/engine/batcher.h"
#include "server/engine/model_manager.h"

namespace scat::serve {

struct FrameRequest {
  cv::Mat image;                        // 8-bit, 3 channels, any size
  PixelOrder order = PixelOrder::kBgr;  // of `image`
  double scale = 1.0;                   // output size = frame size x scale, in (0, 1]
  Priority priority = Priority::kLive;
  BatchJob::Clock::time_point deadline = BatchJob::Clock::time_point::max();
  std::function<bool()> is_cancelled;  // may be empty
};

struct FrameResult {
  DepthResult depth;  // at the output size
  std::shared_ptr<const LoadedModel> model;
  double queue_seconds = 0, inference_seconds = 0;
  int batch_size = 0;
};

// A frame submitted to the batcher, not yet finished.
struct PendingFrame {
  std::shared_ptr<BatchJob> job;
  std::future<StatusOr<BatchOutput>> future;
  int out_width = 0, out_height = 0;
};

class DepthEngine {
 public:
  DepthEngine(const ModelManager* models, Batcher* batcher) : models_(models), batcher_(batcher) {}

  // UNAVAILABLE before a model is loaded, INVALID_ARGUMENT for a bad image or scale, and
  // the batcher's admission errors (RESOURCE_EXHAUSTED, UNAVAILABLE).
  StatusOr<PendingFrame> Submit(const FrameRequest& request) const;
  // Waits for the forward pass and postprocesses. The batcher's completion status
  // (DEADLINE_EXCEEDED, CANCELLED, INTERNAL, UNAVAILABLE) otherwise.
  StatusOr<FrameResult> Finish(PendingFrame pending) const;
  // Submit + Finish.
  StatusOr<FrameResult> Run(const FrameRequest& request) const;

 private:
  const ModelManager* models_;
  Batcher* batcher_;
};

}  // namespace scat::serve
