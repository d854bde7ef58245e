#include "core/model/inference_depth_net.h"

#include <torch/torch.h>

namespace scat {

namespace {
constexpr auto kNHWC = c10::MemoryFormat::ChannelsLast;

// Reflection pad of 1 on H and W that keeps NHWC memory.
torch::Tensor ReflectPad1(const torch::Tensor& x) {
  const int64_t N = x.size(0), C = x.size(1), H = x.size(2), W = x.size(3);
  auto out = torch::empty({N, C, H + 2, W + 2}, x.options().memory_format(kNHWC));
  auto inner = out.slice(3, 1, W + 1);
  inner.slice(2, 1, H + 1).copy_(x);
  inner.slice(2, 0, 1).copy_(x.slice(2, 1, 2));
  inner.slice(2, H + 1, H + 2).copy_(x.slice(2, H - 2, H - 1));
  out.slice(3, 0, 1).copy_(out.slice(3, 2, 3));
  out.slice(3, W + 1, W + 2).copy_(out.slice(3, W - 1, W));
  return out;
}

// cat([nearest_x2(x), skip * factor], dim=1) written once into an NHWC tensor.
torch::Tensor UpsampleConcat(const torch::Tensor& x, const torch::Tensor* skip, double factor) {
  const int64_t N = x.size(0), C1 = x.size(1), H = x.size(2), W = x.size(3);
  const int64_t C2 = skip ? skip->size(1) : 0, Ct = C1 + C2;
  auto out = torch::empty({N, Ct, 2 * H, 2 * W}, x.options().memory_format(kNHWC));
  // View the first C1 channels as (N, C1, H, 2, W, 2) and broadcast x into it.
  const int64_t sW = Ct, sH = 2 * W * Ct, sN = 2 * H * 2 * W * Ct;
  auto up = out.as_strided({N, C1, H, 2, W, 2}, {sN, 1, 2 * sH, sH, 2 * sW, sW}, out.storage_offset());
  up.copy_(x.unsqueeze(3).unsqueeze(5).expand({N, C1, H, 2, W, 2}));
  if (skip) {
    auto dst = out.slice(1, C1, Ct);
    if (factor == 1.0) dst.copy_(*skip);
    else torch::mul_out(dst, *skip, torch::scalar_tensor(factor, skip->options()));
  }
  return out;
}
}  // namespace

torch::Tensor InferenceDepthNet::Conv::operator()(const torch::Tensor& x) const {
  return torch::conv2d(x, weight, bias, {stride, stride}, {padding, padding});
}

InferenceDepthNet::Conv InferenceDepthNet::Fold(const torch::nn::Conv2d& conv, const torch::nn::BatchNorm2d& bn) {
  torch::NoGradGuard ng;
  auto scale = bn->weight / torch::sqrt(bn->running_var + bn->options.eps());
  Conv c;
  c.weight = (conv->weight * scale.view({-1, 1, 1, 1})).contiguous(kNHWC);
  auto b = conv->bias.defined() ? conv->bias : torch::zeros_like(bn->running_mean);
  c.bias = ((b - bn->running_mean) * scale + bn->bias).contiguous();
  c.stride = conv->options.stride()->at(0);
  c.padding = conv->weight.size(2) / 2;  // every encoder conv pads k/2
  return c;
}

InferenceDepthNet::Conv InferenceDepthNet::Plain(const torch::nn::Conv2d& conv) {
  torch::NoGradGuard ng;
  Conv c;
  c.weight = conv->weight.detach().clone().contiguous(kNHWC);
  c.bias = conv->bias.detach().clone();
  return c;
}

InferenceDepthNet::InferenceDepthNet(const DepthNet& net, bool all_scales, Precision precision)
    : arch_(net->arch()), all_scales_(all_scales), precision_(precision) {
  const auto& trunk = net->encoder->encoder;
  stem_ = Fold(trunk->conv1, trunk->bn1);
  for (const auto& layer : {trunk->layer1, trunk->layer2, trunk->layer3, trunk->layer4}) {
    std::vector<Block> blocks;
    for (const auto& m : layer->children()) {
      Block b;
      torch::nn::Sequential ds{nullptr};
      if (auto* basic = m->as<BasicBlockImpl>()) {
        b.convs = {Fold(basic->conv1, basic->bn1), Fold(basic->conv2, basic->bn2)};
        ds = basic->downsample;
      } else if (auto* bott = m->as<BottleneckImpl>()) {
        b.convs = {Fold(bott->conv1, bott->bn1), Fold(bott->conv2, bott->bn2), Fold(bott->conv3, bott->bn3)};
        ds = bott->downsample;
      }
      if (ds) {
        b.has_downsample = true;
        b.downsample = Fold(torch::nn::Conv2d(std::dynamic_pointer_cast<torch::nn::Conv2dImpl>(ds->ptr(0))),
                            torch::nn::BatchNorm2d(std::dynamic_pointer_cast<torch::nn::BatchNorm2dImpl>(ds->ptr(1))));
      }
      blocks.push_back(std::move(b));
    }
    layers_.push_back(std::move(blocks));
  }
  const auto& dec = net->decoder;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 2; ++j) upconv_[i][j] = Plain(dec->upconv(i, j)->conv->conv);
    skip_factor_[i] = dec->skip_factor(i);
  }
  for (int s = 0; s < 4; ++s) dispconv_[s] = Plain(dec->dispconv(s)->conv);
  if (precision_ == Precision::kBFloat16) {
    auto to_bf16 = [](Conv& c) {
      c.weight = c.weight.to(torch::kBFloat16).contiguous(kNHWC);
      c.bias = c.bias.to(torch::kBFloat16);
    };
    to_bf16(stem_);
    for (auto& layer : layers_) {
      for (auto& b : layer) {
        for (auto& c : b.convs) to_bf16(c);
        if (b.has_downsample) to_bf16(b.downsample);
      }
    }
    for (auto& pair : upconv_) {
      for (auto& c : pair) to_bf16(c);
    }
    for (auto& c : dispconv_) to_bf16(c);
  }
}

std::vector<torch::Tensor> InferenceDepthNet::forward(const torch::Tensor& images) const {
  return Decode(Encode(images));
}

std::vector<torch::Tensor> InferenceDepthNet::Encode(const torch::Tensor& images) const {
  auto x = ((images - 0.45) / 0.225).contiguous(kNHWC);
  if (precision_ == Precision::kBFloat16) x = x.to(torch::kBFloat16).contiguous(kNHWC);
  std::vector<torch::Tensor> f;
  f.reserve(5);
  x = stem_(x).relu_();
  f.push_back(x);
  x = torch::max_pool2d(x, 3, 2, 1);
  for (const auto& layer : layers_) {
    for (const auto& b : layer) {
      auto identity = b.has_downsample ? b.downsample(x) : x;
      auto y = x;
      for (size_t k = 0; k < b.convs.size(); ++k) {
        y = b.convs[k](y);
        if (k + 1 < b.convs.size()) y.relu_();
      }
      y.add_(identity);
      x = y.relu_();
    }
    f.push_back(x);
  }
  return f;
}

std::vector<torch::Tensor> InferenceDepthNet::Decode(const std::vector<torch::Tensor>& f) const {
  std::vector<torch::Tensor> disp;
  torch::Tensor x = f[4];
  for (int i = 4; i >= 0; --i) {
    x = torch::elu(upconv_[i][0](ReflectPad1(x)));
    x = UpsampleConcat(x, i > 0 ? &f[i - 1] : nullptr, skip_factor_[i]);
    x = torch::elu(upconv_[i][1](ReflectPad1(x)));
    if (i < 4 && (all_scales_ || i == 0)) {
      auto d = dispconv_[i](ReflectPad1(x)).sigmoid_();
      disp.push_back(d.to(torch::kFloat).contiguous());
    }
  }
  if (all_scales_) std::reverse(disp.begin(), disp.end());
  return disp;
}

}  // namespace scat
