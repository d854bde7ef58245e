// ResNet-18/34/50 feature encoder as used by Monodepth2 (built from scratch, no pretrained
// weights). Parameter names match a torchvision ResNet held in a member called `encoder`, so
// a Monodepth2 `encoder.pth` maps one to one (REFERENCE §2); the unused classifier `fc` is
// left out.
//
// Thread-safety: forward() in eval mode may run concurrently; training mode updates
// batch-norm statistics and must not.
#pragma once

#include <torch/nn.h>

#include <vector>

namespace scat {

// conv3x3 -> bn -> relu -> conv3x3 -> bn, + identity/downsample, relu.
class BasicBlockImpl : public torch::nn::Module {
 public:
  static constexpr int kExpansion = 1;
  BasicBlockImpl(int in_planes, int planes, int stride);
  torch::Tensor forward(const torch::Tensor& x);

  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr};
  torch::nn::Sequential downsample{nullptr};
};
TORCH_MODULE(BasicBlock);

// conv1x1 -> conv3x3(stride) -> conv1x1(x4), torchvision's v1.5 layout.
class BottleneckImpl : public torch::nn::Module {
 public:
  static constexpr int kExpansion = 4;
  BottleneckImpl(int in_planes, int planes, int stride);
  torch::Tensor forward(const torch::Tensor& x);

  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, conv3{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr}, bn2{nullptr}, bn3{nullptr};
  torch::nn::Sequential downsample{nullptr};
};
TORCH_MODULE(Bottleneck);

// The torchvision trunk (conv1, bn1, layer1..4). Owned by ResnetEncoder.
class ResNetTrunkImpl : public torch::nn::Module {
 public:
  ResNetTrunkImpl(int num_layers, int in_channels);

  torch::nn::Conv2d conv1{nullptr};
  torch::nn::BatchNorm2d bn1{nullptr};
  torch::nn::Sequential layer1{nullptr}, layer2{nullptr}, layer3{nullptr}, layer4{nullptr};
};
TORCH_MODULE(ResNetTrunk);

class ResnetEncoderImpl : public torch::nn::Module {
 public:
  // num_input_images: 1 for depth (3 channels), 2 for pose (6 channels).
  ResnetEncoderImpl(int num_layers, int num_input_images);

  // x: (B, 3·num_input_images, H, W) in [0, 1]. Returns f0..f4 at H/2 .. H/32.
  std::vector<torch::Tensor> forward(const torch::Tensor& x);

  // Channels of f0..f4.
  const std::vector<int>& num_ch_enc() const { return num_ch_enc_; }

  ResNetTrunk encoder{nullptr};

 private:
  std::vector<int> num_ch_enc_;
};
TORCH_MODULE(ResnetEncoder);

}  // namespace scat
