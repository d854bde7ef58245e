#include "core/model/depth_net.h"

namespace scat {

DepthNetImpl::DepthNetImpl(const Architecture& arch) : arch_(arch) {
  encoder = register_module("encoder", ResnetEncoder(arch.num_layers, 1));
  decoder = register_module("decoder", DepthDecoder(encoder->num_ch_enc(), arch));
}

std::vector<torch::Tensor> DepthNetImpl::forward(const torch::Tensor& images) {
  return decoder->forward(encoder->forward(images));
}

PoseNetImpl::PoseNetImpl(int num_layers, double translation_gain) : translation_gain_(translation_gain) {
  encoder = register_module("encoder", ResnetEncoder(num_layers, 2));
  decoder = register_module("decoder", PoseDecoder(encoder->num_ch_enc()[4], 2));
}

PosePrediction PoseNetImpl::forward(const torch::Tensor& earlier, const torch::Tensor& later) {
  auto [axisangle, translation] = decoder->forward(encoder->forward(torch::cat({earlier, later}, 1)));
  translation = translation.select(1, 0);
  if (translation_gain_ != 1.0) translation = translation * translation_gain_;
  return {axisangle.select(1, 0), translation};
}

}  // namespace scat
