// LoadedModel: one checkpoint ready to serve, with the names the API reports for it.
//
// Immutable once built and shared through shared_ptr<const LoadedModel>: a request keeps
// the model it was preprocessed for alive until it finishes, so a hot reload never changes
// the network under a request in flight.
#pragma once

#include <memory>
#include <string>

#include "core/estimator/depth_estimator.h"

namespace scat::serve {

struct ModelIdentity {
  std::string model_id;       // checkpoint file name, e.g. "default.ckpt"
  std::string version;        // first 12 hex digits of the weights' SHA-256 ("unknown" when absent)
  std::string training_mode;  // metadata.training_mode
  std::string precision = "fp32";  // the arithmetic it is served in (fp32, bf16)
};

struct LoadedModel {
  std::shared_ptr<const DepthEstimator> estimator;
  std::string path;     // the checkpoint file it came from
  ModelIdentity identity;
  double load_seconds = 0;  // read + validate + warm-up
};

// Identity of a model read from `path` with `metadata`, served in `precision`.
ModelIdentity IdentityOf(const std::string& path, const CheckpointMetadata& metadata,
                         Precision precision = Precision::kFloat32);

}  // namespace scat::serve
