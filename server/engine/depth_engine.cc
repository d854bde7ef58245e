#include "server/engine/depth_engine.h"

#include <torch/torch.h>

#include <cmath>

namespace scat::serve {

StatusOr<PendingFrame> DepthEngine::Submit(const FrameRequest& request) const {
  auto model = models_->Current();
  if (!model) return UnavailableError("no model is loaded yet; the server is not ready");
  if (!(request.scale > 0 && request.scale <= 1))
    return InvalidArgumentError("scale must be in (0, 1], got " + std::to_string(request.scale));
  auto job = std::make_shared<BatchJob>();
  {
    ASSIGN_OR_RETURN(job->input, model->estimator->Preprocess({request.image}, request.order));
  }
  job->model = model;
  job->priority = request.priority;
  job->deadline = request.deadline;
  job->is_cancelled = request.is_cancelled;
  PendingFrame p;
  p.out_width = std::max(1, static_cast<int>(std::lround(request.image.cols * request.scale)));
  p.out_height = std::max(1, static_cast<int>(std::lround(request.image.rows * request.scale)));
  p.future = job->result.get_future();
  p.job = job;
  RETURN_IF_ERROR(batcher_->Submit(std::move(job)));
  return p;
}

StatusOr<FrameResult> DepthEngine::Finish(PendingFrame pending) const {
  StatusOr<BatchOutput> batch = InternalError("the batcher gave no result");
  try {
    batch = pending.future.get();
  } catch (const std::exception& e) {  // a broken promise: the batcher dropped the job
    return InternalError(std::string("the batcher dropped the frame: ") + e.what());
  }
  ASSIGN_OR_RETURN(BatchOutput out, std::move(batch));
  FrameResult r;
  r.model = pending.job->model;
  ASSIGN_OR_RETURN(r.depth, r.model->estimator->Postprocess(out.disparity, pending.out_width, pending.out_height));
  r.queue_seconds = out.queue_seconds;
  r.inference_seconds = out.inference_seconds;
  r.batch_size = out.batch_size;
  return r;
}

StatusOr<FrameResult> DepthEngine::Run(const FrameRequest& request) const {
  ASSIGN_OR_RETURN(PendingFrame p, Submit(request));
  return Finish(std::move(p));
}

}  // namespace scat::serve
