#include "trainer/adversarial/noise_generator.h"

#include <torch/torch.h>

namespace scat::adversarial {

torch::Tensor ApplyGenerator(const std::vector<torch::Tensor>& params, bool image_conditioned, const torch::Tensor& z,
                             const torch::Tensor& x) {
  // The 1x1 convolutions run channels-last: there each is one matrix product over the pixels
  // (oneDNN), forward and backward about 10x faster than in NCHW on full-resolution planes
  // of 3-20 channels (measured: 34 against 329 ms for the four layers on 12 frames at 320x96).
  torch::Tensor h = (image_conditioned ? torch::cat({z, x}, 1) : z).contiguous(torch::MemoryFormat::ChannelsLast);
  const size_t layers = params.size() / 2;
  for (size_t i = 0; i < layers; ++i) {
    h = torch::conv2d(h, params[2 * i], params[2 * i + 1]);
    if (i + 1 < layers) h = torch::relu(h);
  }
  return z + h.contiguous();
}

NoiseGeneratorImpl::NoiseGeneratorImpl(NoiseGeneratorOptions options) : options_(options) {
  const int in = options_.image_conditioned ? 2 * options_.channels : options_.channels;
  const int widths[5] = {in, options_.hidden, options_.hidden, options_.hidden, options_.channels};
  for (int i = 0; i < 4; ++i) {
    auto w = torch::empty({widths[i + 1], widths[i], 1, 1}).normal_(0.0, options_.init_std);
    register_parameter("w" + std::to_string(i), w);
    register_parameter("b" + std::to_string(i), torch::zeros({widths[i + 1]}));
  }
}

torch::Tensor NoiseGeneratorImpl::forward(const torch::Tensor& z, const torch::Tensor& x) {
  return ApplyGenerator(parameters(), options_.image_conditioned, z, x);
}

}  // namespace scat::adversarial
