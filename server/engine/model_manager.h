// ModelManager: which model serves now, its warm-up, and hot reload.
//
// Load() reads a checkpoint beside the one serving, validates it (a warm-up forward pass at
// the network size must give a finite disparity of the right shape), and only then swaps
// it in atomically; requests already holding the old model finish on it. A checkpoint that
// fails any step is refused with its status and the old model keeps serving. Reload paths
// are confined to the configured model directory.
//
// Thread-safety: Current() may be called from any thread at any time (lock-free for the
// caller in practice: one shared_ptr copy under a mutex); Load()/Reload() are serialised.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "core/estimator/depth_estimator.h"
#include "core/util/status.h"
#include "server/engine/loaded_model.h"

namespace scat::serve {

class EngineMetrics;

// Reads a checkpoint into an estimator. The default uses DepthEstimator::Create; tests
// substitute one that wraps a fake DepthModel.
using EstimatorLoader =
    std::function<StatusOr<std::shared_ptr<const DepthEstimator>>(const std::string& path)>;

struct ModelManagerOptions {
  // Directory that ReloadModel may load from; empty means the directory of the first model
  // loaded. Default: empty.
  std::string model_dir;
  // Forward passes at the network size before a model is declared ready (at least 1: the
  // first one is also the validation). Default: 2.
  int warmup_runs = 2;
  // Estimator settings (device, fast path, network size) for every model loaded.
  // Default: DepthEstimatorOptions's defaults.
  DepthEstimatorOptions estimator;
};

struct ReloadResult {
  ModelIdentity previous;
  ModelIdentity current;
  double load_seconds = 0;
};

class ModelManager {
 public:
  // `loader` empty: DepthEstimator::Create(path, options.estimator). `metrics` may be null
  // and must outlive the manager. No model is loaded yet.
  ModelManager(ModelManagerOptions options, EstimatorLoader loader, EngineMetrics* metrics);

  // Loads, validates, warms up and swaps in `path` (any path: the server's own --model).
  // Errors of the loader (NOT_FOUND, DATA_LOSS, FAILED_PRECONDITION, ...) or
  // FAILED_PRECONDITION when the warm-up output is wrong.
  StatusOr<ReloadResult> Load(const std::string& path);

  // The admin reload: `checkpoint` is a file name or path inside the model directory (empty:
  // the current model's file). PERMISSION_DENIED outside the directory, FAILED_PRECONDITION
  // before any model is loaded; else as Load().
  StatusOr<ReloadResult> Reload(const std::string& checkpoint);

  // The model serving now; null before the first successful Load().
  std::shared_ptr<const LoadedModel> Current() const;

  const std::string& model_dir() const { return options_.model_dir; }

 private:
  ModelManagerOptions options_;
  EstimatorLoader loader_;
  EngineMetrics* const metrics_;
  std::mutex load_mu_;  // serialises Load/Reload
  mutable std::mutex mu_;
  std::shared_ptr<const LoadedModel> current_;  // guarded by mu_
};

}  // namespace scat::serve
