// The inference-time fast path of DepthNet: the same function, computed faster on CPU.
//
// Built from a trained DepthNet in eval mode. Differences from the module's forward:
//  - batch-norm folded into the preceding convolution (eval statistics);
//  - every activation and weight in channels-last (NHWC) memory, kept so through the whole
//    network: this LibTorch's oneDNN convolutions are 10-30x faster in NHWC for the decoder's
//    few-channel layers (REFERENCE §6), and reflection padding, nearest upsampling and the
//    skip concatenation are done here in a layout-preserving way (LibTorch's own return NCHW);
//  - nearest x2 upsampling, κ scaling and concatenation fused into one write;
//  - only the requested disparity heads are computed (scale 0 by default).
// Outputs equal DepthNet::forward within 1e-4 relative (tests/core/model).
//
// Precision::kBFloat16 (precision.h) keeps the folded weights, the biases and every
// activation in bfloat16 (the input is normalised in float32 first, the disparities come back
// as float32); its error against float32 is measured in tests/core/model and bench.
//
// Thread-safety: immutable after construction; forward() may run concurrently.
#pragma once

#include <torch/types.h>

#include <vector>

#include "core/model/depth_net.h"
#include "core/model/precision.h"

namespace scat {

class InferenceDepthNet {
 public:
  // `net` is read once; later changes to it are not seen. all_scales: compute the four heads.
  explicit InferenceDepthNet(const DepthNet& net, bool all_scales = false, Precision precision = Precision::kFloat32);

  // images: (B, 3, H, W) RGB in [0, 1], any memory format. Returns disparities at scale 0
  // (and 1..3 when all_scales), NCHW-shaped (B, 1, H/2^s, W/2^s).
  std::vector<torch::Tensor> forward(const torch::Tensor& images) const;

  // The two halves of forward(): encoder features f0..f4 (NHWC), and the decoder on them.
  std::vector<torch::Tensor> Encode(const torch::Tensor& images) const;
  std::vector<torch::Tensor> Decode(const std::vector<torch::Tensor>& features) const;

  const Architecture& arch() const { return arch_; }
  Precision precision() const { return precision_; }

 private:
  struct Conv {
    torch::Tensor weight, bias;
    int64_t stride = 1, padding = 0;
    torch::Tensor operator()(const torch::Tensor& x) const;
  };
  struct Block {
    std::vector<Conv> convs;  // 2 (basic) or 3 (bottleneck)
    bool has_downsample = false;
    Conv downsample;
  };

  static Conv Fold(const torch::nn::Conv2d& conv, const torch::nn::BatchNorm2d& bn);
  static Conv Plain(const torch::nn::Conv2d& conv);

  Architecture arch_;
  bool all_scales_;
  Precision precision_;
  Conv stem_;
  std::vector<std::vector<Block>> layers_;
  Conv upconv_[5][2];
  Conv dispconv_[4];
  double skip_factor_[5];
};

}  // namespace scat
