// The Monodepth2 depth decoder with SDN (κ-scaled long skips), REFERENCE §1-2.
//
// Parameter names match Monodepth2's `decoder.{0..13}` ModuleList (upconv(4,0), upconv(4,1),
// ..., upconv(0,1), then dispconv 0..3), so a reference depth.pth imports one to one.
//
// Thread-safety: forward() may run concurrently (the decoder has no batch-norm).
#pragma once

#include <torch/nn.h>

#include <array>
#include <vector>

#include "core/model/architecture.h"

namespace scat {

// Reflection pad 1 + 3x3 conv (Monodepth2's Conv3x3). Parameter path: conv.{weight,bias}.
class Conv3x3Impl : public torch::nn::Module {
 public:
  Conv3x3Impl(int in, int out);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv{nullptr};
};
TORCH_MODULE(Conv3x3);

// Conv3x3 + ELU. Parameter path: conv.conv.{weight,bias}.
class ConvBlockImpl : public torch::nn::Module {
 public:
  ConvBlockImpl(int in, int out);
  torch::Tensor forward(const torch::Tensor& x);
  Conv3x3 conv{nullptr};
};
TORCH_MODULE(ConvBlock);

inline constexpr int kNumScales = 4;
inline constexpr std::array<int, 5> kDecoderChannels = {16, 32, 64, 128, 256};

class DepthDecoderImpl : public torch::nn::Module {
 public:
  DepthDecoderImpl(const std::vector<int>& num_ch_enc, const Architecture& arch);

  // features: f0..f4 from ResnetEncoder. Returns sigmoid disparities at scales 0..3
  // (scale s is (B, 1, H/2^s, W/2^s)).
  std::vector<torch::Tensor> forward(const std::vector<torch::Tensor>& features);

  ConvBlock upconv(int i, int j) const { return upconv_[2 * i + j]; }
  Conv3x3 dispconv(int s) const { return dispconv_[s]; }
  // Factor on the skip that enters stage i (1..4).
  double skip_factor(int i) const { return skip_factor_[i]; }

  torch::nn::ModuleList decoder{nullptr};

 private:
  std::vector<ConvBlock> upconv_;   // index 2·i + j
  std::vector<Conv3x3> dispconv_;
  std::array<double, 5> skip_factor_{};
};
TORCH_MODULE(DepthDecoder);

}  // namespace scat
