#include "core/model/resnet_encoder.h"

#include "core/model/max_pool.h"

#include <stdexcept>

namespace scat {
namespace nn = torch::nn;

namespace {
nn::Conv2d Conv(int in, int out, int k, int stride, int pad) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, k).stride(stride).padding(pad).bias(false));
}

nn::Sequential Downsample(int in, int out, int stride) {
  if (stride == 1 && in == out) return nullptr;
  return nn::Sequential(Conv(in, out, 1, stride, 0), nn::BatchNorm2d(out));
}

template <typename Block>
nn::Sequential MakeLayer(int& in_planes, int planes, int blocks, int stride) {
  nn::Sequential layer;
  layer->push_back(Block(in_planes, planes, stride));
  in_planes = planes * Block::Impl::kExpansion;
  for (int i = 1; i < blocks; ++i) layer->push_back(Block(in_planes, planes, 1));
  return layer;
}
}  // namespace

BasicBlockImpl::BasicBlockImpl(int in_planes, int planes, int stride) {
  conv1 = register_module("conv1", Conv(in_planes, planes, 3, stride, 1));
  bn1 = register_module("bn1", nn::BatchNorm2d(planes));
  conv2 = register_module("conv2", Conv(planes, planes, 3, 1, 1));
  bn2 = register_module("bn2", nn::BatchNorm2d(planes));
  auto ds = Downsample(in_planes, planes * kExpansion, stride);
  if (ds) downsample = register_module("downsample", ds);
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  auto out = torch::relu(bn1(conv1(x)));
  out = bn2(conv2(out));
  out += downsample ? downsample->forward(x) : x;
  return torch::relu(out);
}

BottleneckImpl::BottleneckImpl(int in_planes, int planes, int stride) {
  conv1 = register_module("conv1", Conv(in_planes, planes, 1, 1, 0));
  bn1 = register_module("bn1", nn::BatchNorm2d(planes));
  conv2 = register_module("conv2", Conv(planes, planes, 3, stride, 1));
  bn2 = register_module("bn2", nn::BatchNorm2d(planes));
  conv3 = register_module("conv3", Conv(planes, planes * kExpansion, 1, 1, 0));
  bn3 = register_module("bn3", nn::BatchNorm2d(planes * kExpansion));
  auto ds = Downsample(in_planes, planes * kExpansion, stride);
  if (ds) downsample = register_module("downsample", ds);
}

torch::Tensor BottleneckImpl::forward(const torch::Tensor& x) {
  auto out = torch::relu(bn1(conv1(x)));
  out = torch::relu(bn2(conv2(out)));
  out = bn3(conv3(out));
  out += downsample ? downsample->forward(x) : x;
  return torch::relu(out);
}

ResNetTrunkImpl::ResNetTrunkImpl(int num_layers, int in_channels) {
  conv1 = register_module("conv1", Conv(in_channels, 64, 7, 2, 3));
  bn1 = register_module("bn1", nn::BatchNorm2d(64));
  int in_planes = 64;
  int blocks[4];
  if (num_layers == 18) { blocks[0] = 2; blocks[1] = 2; blocks[2] = 2; blocks[3] = 2; }
  else if (num_layers == 34 || num_layers == 50) { blocks[0] = 3; blocks[1] = 4; blocks[2] = 6; blocks[3] = 3; }
  else throw std::invalid_argument("ResNet depth must be 18, 34 or 50");
  const int planes[4] = {64, 128, 256, 512};
  const int strides[4] = {1, 2, 2, 2};
  nn::Sequential* layers[4] = {&layer1, &layer2, &layer3, &layer4};
  for (int i = 0; i < 4; ++i) {
    nn::Sequential l = num_layers == 50 ? MakeLayer<Bottleneck>(in_planes, planes[i], blocks[i], strides[i])
                                        : MakeLayer<BasicBlock>(in_planes, planes[i], blocks[i], strides[i]);
    *layers[i] = register_module("layer" + std::to_string(i + 1), l);
  }
  // torchvision's initialisation: Kaiming normal (fan_out, relu) for convs, BN to identity.
  for (auto& m : modules(/*include_self=*/false)) {
    if (auto* c = m->as<nn::Conv2d>()) {
      nn::init::kaiming_normal_(c->weight, 0.0, torch::kFanOut, torch::kReLU);
    } else if (auto* b = m->as<nn::BatchNorm2d>()) {
      nn::init::ones_(b->weight);
      nn::init::zeros_(b->bias);
    }
  }
}

ResnetEncoderImpl::ResnetEncoderImpl(int num_layers, int num_input_images) {
  encoder = register_module("encoder", ResNetTrunk(num_layers, 3 * num_input_images));
  num_ch_enc_ = {64, 64, 128, 256, 512};
  if (num_layers > 34)
    for (size_t i = 1; i < num_ch_enc_.size(); ++i) num_ch_enc_[i] *= 4;
}

std::vector<torch::Tensor> ResnetEncoderImpl::forward(const torch::Tensor& input) {
  std::vector<torch::Tensor> f;
  f.reserve(5);
  auto x = (input - 0.45) / 0.225;
  x = torch::relu(encoder->bn1(encoder->conv1(x)));
  f.push_back(x);
  x = MaxPool3x3Stride2(x);
  f.push_back(encoder->layer1->forward(x));
  f.push_back(encoder->layer2->forward(f.back()));
  f.push_back(encoder->layer3->forward(f.back()));
  f.push_back(encoder->layer4->forward(f.back()));
  return f;
}

}  // namespace scat
