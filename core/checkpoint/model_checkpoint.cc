#include "core/checkpoint/model_checkpoint.h"

#include <torch/cuda.h>

#include "core/checkpoint/module_state.h"

namespace scat {

StatusOr<ModelBundle> ModelFromCheckpoint(const Checkpoint& ckpt, const torch::Device& device) {
  ModelBundle b;
  b.metadata = ckpt.metadata;
  RETURN_IF_ERROR(b.metadata.architecture.Validate());
  try {
    b.depth = DepthNet(b.metadata.architecture);
    RETURN_IF_ERROR(LoadState(*b.depth, ckpt.tensors, "depth."));
    b.depth->to(device);
    b.depth->eval();
    if (b.metadata.has_pose) {
      b.pose = PoseNet(18);
      RETURN_IF_ERROR(LoadState(*b.pose, ckpt.tensors, "pose."));
      b.pose->to(device);
      b.pose->eval();
    }
  } catch (const std::exception& e) {
    return InternalError(std::string("building the model failed: ") + e.what());
  }
  for (const auto& [name, t] : ckpt.tensors) {
    bool known = name.rfind("depth.", 0) == 0 || name.rfind("train.", 0) == 0 ||
                 (b.metadata.has_pose && name.rfind("pose.", 0) == 0);
    if (!known) return FailedPreconditionError("weights do not fit the declared architecture: unexpected tensor '" + name + "'");
  }
  return b;
}

StatusOr<ModelBundle> LoadModel(const std::string& path, const torch::Device& device, Env* env) {
  ASSIGN_OR_RETURN(Checkpoint ckpt, ReadCheckpoint(path, env));
  auto b = ModelFromCheckpoint(ckpt, device);
  if (!b.ok()) return b.status().WithContext(path);
  return b;
}

Checkpoint CheckpointFromModel(CheckpointMetadata metadata, const DepthNet& depth, const PoseNet& pose) {
  Checkpoint c;
  metadata.architecture = depth->arch();
  metadata.has_pose = static_cast<bool>(pose);
  c.metadata = std::move(metadata);
  c.tensors = CollectState(*depth, "depth.");
  if (pose) {
    auto p = CollectState(*pose, "pose.");
    c.tensors.insert(c.tensors.end(), p.begin(), p.end());
  }
  return c;
}

Status SaveModel(const std::string& path, const CheckpointMetadata& metadata, const DepthNet& depth,
                 const PoseNet& pose) {
  return WriteCheckpoint(path, CheckpointFromModel(metadata, depth, pose));
}

StatusOr<torch::Device> ParseDevice(const std::string& s) {
  try {
    torch::Device d(s);
    if (d.is_cuda() && !torch::cuda::is_available())
      return UnavailableError("device '" + s + "' requested but this LibTorch build or machine has no CUDA");
    return d;
  } catch (const std::exception& e) {
    return InvalidArgumentError("unknown device '" + s + "' (expected cpu, cuda or cuda:N)");
  }
}

}  // namespace scat
