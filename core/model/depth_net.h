// DepthNet (ResNet encoder + κ-scaled Monodepth2 decoder) and PoseNet (6-channel ResNet-18
// encoder + pose decoder), the two networks of Monodepth2-style training.
//
// State-dict names: DepthNet `encoder.<encoder.pth key>` and `decoder.<depth.pth key>`;
// PoseNet `encoder.<pose_encoder.pth key>` and `decoder.<pose.pth key>`.
//
// Thread-safety: forward() in eval mode may run concurrently.
#pragma once

#include <torch/nn.h>

#include <vector>

#include "core/model/architecture.h"
#include "core/model/depth_decoder.h"
#include "core/model/pose_decoder.h"
#include "core/model/resnet_encoder.h"

namespace scat {

class DepthNetImpl : public torch::nn::Module {
 public:
  explicit DepthNetImpl(const Architecture& arch);

  // images: (B, 3, H, W) RGB in [0, 1]. Returns sigmoid disparities at scales 0..3.
  std::vector<torch::Tensor> forward(const torch::Tensor& images);

  const Architecture& arch() const { return arch_; }

  ResnetEncoder encoder{nullptr};
  DepthDecoder decoder{nullptr};

 private:
  Architecture arch_;
};
TORCH_MODULE(DepthNet);

struct PosePrediction {
  torch::Tensor axisangle;    // (B, 1, 3)
  torch::Tensor translation;  // (B, 1, 3)
};

class PoseNetImpl : public torch::nn::Module {
 public:
  // Monodepth2 uses a ResNet-18 pose encoder whatever the depth encoder is. Default: 18.
  // translation_gain multiplies the decoder's translation (already x0.01 as Monodepth2's):
  // 1 (the default) is Monodepth2; a larger gain lets the network reach metric translations
  // of a metre per frame, which x0.01 alone makes it learn about a millimetre per step
  // (supervised pose pre-training, loss.pose_weight). Not a parameter: not saved with the
  // weights; the trainer sets it from model.pose_translation_gain.
  explicit PoseNetImpl(int num_layers = 18, double translation_gain = 1.0);
  double translation_gain() const { return translation_gain_; }

  // earlier, later: (B, 3, H, W) in temporal order (for source −1: [I_-1, I_0]; for +1:
  // [I_0, I_+1]). Returns the first of the decoder's two predictions.
  PosePrediction forward(const torch::Tensor& earlier, const torch::Tensor& later);

  ResnetEncoder encoder{nullptr};
  PoseDecoder decoder{nullptr};

 private:
  double translation_gain_ = 1.0;
};
TORCH_MODULE(PoseNet);

}  // namespace scat
