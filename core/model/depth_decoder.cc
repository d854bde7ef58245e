#include "core/model/depth_decoder.h"

namespace scat {
namespace nn = torch::nn;
namespace F = torch::nn::functional;

Conv3x3Impl::Conv3x3Impl(int in, int out) {
  conv = register_module("conv", nn::Conv2d(nn::Conv2dOptions(in, out, 3)));
}

torch::Tensor Conv3x3Impl::forward(const torch::Tensor& x) {
  return conv(F::pad(x, F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReflect)));
}

ConvBlockImpl::ConvBlockImpl(int in, int out) { conv = register_module("conv", Conv3x3(in, out)); }

torch::Tensor ConvBlockImpl::forward(const torch::Tensor& x) { return torch::elu(conv(x)); }

DepthDecoderImpl::DepthDecoderImpl(const std::vector<int>& num_ch_enc, const Architecture& arch) {
  decoder = register_module("decoder", nn::ModuleList());
  upconv_.assign(10, nullptr);
  dispconv_.assign(kNumScales, nullptr);
  for (int i = 4; i >= 0; --i) {
    int in0 = i == 4 ? num_ch_enc[4] : kDecoderChannels[i + 1];
    upconv_[2 * i] = ConvBlock(in0, kDecoderChannels[i]);
    decoder->push_back(upconv_[2 * i]);
    int in1 = kDecoderChannels[i] + (i > 0 ? num_ch_enc[i - 1] : 0);
    upconv_[2 * i + 1] = ConvBlock(in1, kDecoderChannels[i]);
    decoder->push_back(upconv_[2 * i + 1]);
    skip_factor_[i] = i > 0 ? arch.SkipFactor(i) : 1.0;
  }
  for (int s = 0; s < kNumScales; ++s) {
    dispconv_[s] = Conv3x3(kDecoderChannels[s], 1);
    decoder->push_back(dispconv_[s]);
  }
}

std::vector<torch::Tensor> DepthDecoderImpl::forward(const std::vector<torch::Tensor>& f) {
  std::vector<torch::Tensor> disp(kNumScales);
  torch::Tensor x = f[4];
  for (int i = 4; i >= 0; --i) {
    x = upconv_[2 * i]->forward(x);
    x = F::interpolate(x, F::InterpolateFuncOptions()
                              .scale_factor(std::vector<double>{2.0, 2.0})
                              .mode(torch::kNearest));
    if (i > 0) {
      torch::Tensor skip = skip_factor_[i] == 1.0 ? f[i - 1] : f[i - 1] * skip_factor_[i];
      x = torch::cat({x, skip}, 1);
    }
    x = upconv_[2 * i + 1]->forward(x);
    if (i < kNumScales) disp[i] = torch::sigmoid(dispconv_[i]->forward(x));
  }
  return disp;
}

}  // namespace scat
