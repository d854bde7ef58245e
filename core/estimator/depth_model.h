// DepthModel: the seam between the estimator (images, sizes, units) and a network.
//
// A DepthModel maps a batch of model-size RGB images in [0, 1] to sigmoid disparities. The
// server's batcher and the estimator only see this interface; tests use fakes.
//
// Thread-safety: implementations must allow concurrent Predict() calls.
#pragma once

#include <torch/types.h>

#include <memory>

#include "core/checkpoint/model_checkpoint.h"
#include "core/model/precision.h"
#include "core/util/status.h"

namespace scat {

class DepthModel {
 public:
  virtual ~DepthModel() = default;
  // images: (B, 3, H, W) float32 RGB in [0, 1] on device(); H, W multiples of 32, at least 64
  // (the network is fully convolutional; input_height() x input_width() is its training size).
  // Returns (B, 1, H, W) sigmoid disparity. INTERNAL when the network throws.
  virtual StatusOr<torch::Tensor> Predict(const torch::Tensor& images) const = 0;
  virtual const CheckpointMetadata& metadata() const = 0;
  virtual torch::Device device() const = 0;
  // The arithmetic Predict runs in. Default: fp32.
  virtual Precision precision() const { return Precision::kFloat32; }
  int input_height() const { return metadata().architecture.height; }
  int input_width() const { return metadata().architecture.width; }
};

struct TorchDepthModelOptions {
  // Use InferenceDepthNet (folded batch-norm, NHWC). Off runs the plain module. Default: true.
  bool fast_path = true;
  // The fast path's arithmetic (precision.h); bf16 needs fast_path and a CPU with native
  // bfloat16 (the caller checks: DepthEstimator::Create). Default: fp32.
  Precision precision = Precision::kFloat32;
};

// The real network from a loaded bundle (moved to the bundle's device already).
std::unique_ptr<DepthModel> MakeTorchDepthModel(ModelBundle bundle, const torch::Device& device,
                                                const TorchDepthModelOptions& options = {});

}  // namespace scat
