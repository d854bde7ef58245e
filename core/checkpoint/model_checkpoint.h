// Depth (and optionally pose) networks to and from .ckpt files.
//
// Tensor prefixes: "depth." for DepthNet, "pose." for PoseNet, "train." for state the trainer
// adds (optimiser moments, RNG); loading a model ignores "train.".
#pragma once

#include <torch/types.h>

#include <string>

#include "core/checkpoint/checkpoint.h"
#include "core/model/depth_net.h"

namespace scat {

struct ModelBundle {
  CheckpointMetadata metadata;
  DepthNet depth{nullptr};
  PoseNet pose{nullptr};  // null unless metadata.has_pose
};

// Builds the networks the metadata declares and loads their weights strictly, on `device`,
// in eval mode. Errors as ReadCheckpoint and LoadState.
StatusOr<ModelBundle> ModelFromCheckpoint(const Checkpoint& ckpt, const torch::Device& device);
StatusOr<ModelBundle> LoadModel(const std::string& path, const torch::Device& device, Env* env = Env::Default());

// metadata.architecture must equal depth->arch(); has_pose is set from `pose`.
Checkpoint CheckpointFromModel(CheckpointMetadata metadata, const DepthNet& depth, const PoseNet& pose);
Status SaveModel(const std::string& path, const CheckpointMetadata& metadata, const DepthNet& depth,
                 const PoseNet& pose);

// Parses "cpu", "cuda", "cuda:1"; UNAVAILABLE when CUDA is asked for and absent.
StatusOr<torch::Device> ParseDevice(const std::string& s);

}  // namespace scat
