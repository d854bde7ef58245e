#include "server/engine/model_manager.h"

#include <torch/torch.h>

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>

#include "server/engine/engine_metrics.h"

namespace scat::serve {
namespace fs = std::filesystem;

namespace {

// One forward pass at the network size: shape and finiteness of the output.
Status WarmUp(const DepthEstimator& est, int runs) {
  auto input = torch::full({1, 3, est.input_height(), est.input_width()}, 0.5f,
                           torch::TensorOptions().device(est.model().device()));
  for (int i = 0; i < std::max(1, runs); ++i) {
    ASSIGN_OR_RETURN(torch::Tensor disp, est.model().Predict(input));
    if (i > 0) continue;
    if (disp.dim() != 4 || disp.size(0) != 1 || disp.size(1) != 1 || disp.size(2) != est.input_height() ||
        disp.size(3) != est.input_width())
      return FailedPreconditionError("warm-up forward pass gave a disparity of shape " +
                                     c10::str(disp.sizes()) + ", expected [1, 1, " +
                                     std::to_string(est.input_height()) + ", " +
                                     std::to_string(est.input_width()) + "]");
    if (!torch::isfinite(disp).all().item<bool>())
      return FailedPreconditionError("warm-up forward pass gave non-finite disparities");
  }
  return Status::Ok();
}

}  // namespace

ModelManager::ModelManager(ModelManagerOptions options, EstimatorLoader loader, EngineMetrics* metrics)
    : options_(std::move(options)), loader_(std::move(loader)), metrics_(metrics) {
  if (!loader_) {
    DepthEstimatorOptions eo = options_.estimator;
    loader_ = [eo](const std::string& path) -> StatusOr<std::shared_ptr<const DepthEstimator>> {
      ASSIGN_OR_RETURN(std::unique_ptr<DepthEstimator> e, DepthEstimator::Create(path, eo));
      return std::shared_ptr<const DepthEstimator>(std::move(e));
    };
  }
}

std::shared_ptr<const LoadedModel> ModelManager::Current() const {
  std::lock_guard<std::mutex> lock(mu_);
  return current_;
}

StatusOr<ReloadResult> ModelManager::Load(const std::string& path) {
  std::lock_guard<std::mutex> serial(load_mu_);
  const auto start = std::chrono::steady_clock::now();
  auto loaded = std::make_shared<LoadedModel>();
  loaded->path = path;
  {
    auto est = loader_(path);
    if (!est.ok()) return est.status().WithContext("cannot load " + path);
    loaded->estimator = std::move(est).value();
  }
  RETURN_IF_ERROR(WarmUp(*loaded->estimator, options_.warmup_runs).WithContext("refusing " + path));
  loaded->identity = IdentityOf(path, loaded->estimator->metadata(), loaded->estimator->precision());
  loaded->load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  ReloadResult r;
  r.current = loaded->identity;
  r.load_seconds = loaded->load_seconds;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (current_) r.previous = current_->identity;
    if (options_.model_dir.empty()) options_.model_dir = fs::absolute(path).parent_path().string();
    current_ = loaded;
  }
  if (metrics_) metrics_->ModelServing(loaded->identity, loaded->load_seconds);
  spdlog::info("event=model_serving model={} version={} training_mode={} load_s={:.3f}", r.current.model_id,
               r.current.version, r.current.training_mode, r.load_seconds);
  return r;
}

StatusOr<ReloadResult> ModelManager::Reload(const std::string& checkpoint) {
  auto current = Current();
  if (!current) return FailedPreconditionError("no model is loaded yet; cannot reload");
  std::string dir;
  {
    std::lock_guard<std::mutex> lock(mu_);
    dir = options_.model_dir;
  }
  fs::path target = checkpoint.empty() ? fs::path(current->path) : fs::path(checkpoint);
  if (target.is_relative() && !checkpoint.empty()) target = fs::path(dir) / target;
  // Absolute first: weakly_canonical keeps a relative path relative when nothing of it exists.
  std::error_code ec_dir, ec_target;
  const fs::path canon_dir = fs::weakly_canonical(fs::absolute(dir), ec_dir);
  const fs::path canon = fs::weakly_canonical(fs::absolute(target), ec_target);
  auto rel = canon.lexically_relative(canon_dir);
  StatusOr<ReloadResult> r =
      PermissionDeniedError("checkpoint " + target.string() + " is outside the model directory " + dir);
  if (!ec_dir && !ec_target && !rel.empty() && *rel.begin() != "..") r = Load(canon.string());
  if (metrics_) metrics_->ReloadDone(r.ok());
  if (!r.ok())
    spdlog::warn("event=reload_refused serving={} code={} message=\"{}\"", current->identity.model_id,
                 StatusCodeName(r.status().code()), r.status().message());
  return r;
}

}  // namespace scat::serve
