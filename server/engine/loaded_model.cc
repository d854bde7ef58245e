#include "server/engine/loaded_model.h"

#include <filesystem>

namespace scat::serve {

ModelIdentity IdentityOf(const std::string& path, const CheckpointMetadata& metadata, Precision precision) {
  ModelIdentity id;
  id.model_id = std::filesystem::path(path).filename().string();
  id.version = metadata.weights_sha256.empty() ? "unknown" : metadata.weights_sha256.substr(0, 12);
  id.training_mode = metadata.training_mode;
  id.precision = PrecisionName(precision);
  return id;
}

}  // namespace scat::serve
