#include "core/model/pose_decoder.h"

namespace scat {
namespace nn = torch::nn;

PoseDecoderImpl::PoseDecoderImpl(int encoder_channels, int num_frames_to_predict_for)
    : num_frames_(num_frames_to_predict_for) {
  net = register_module("net", nn::ModuleList());
  convs_[0] = nn::Conv2d(nn::Conv2dOptions(encoder_channels, 256, 1));
  convs_[1] = nn::Conv2d(nn::Conv2dOptions(256, 256, 3).padding(1));
  convs_[2] = nn::Conv2d(nn::Conv2dOptions(256, 256, 3).padding(1));
  convs_[3] = nn::Conv2d(nn::Conv2dOptions(256, 6 * num_frames_, 1));
  for (auto& c : convs_) net->push_back(c);
}

std::pair<torch::Tensor, torch::Tensor> PoseDecoderImpl::forward(const std::vector<torch::Tensor>& f) {
  auto x = torch::relu(convs_[0]->forward(f.back()));
  x = torch::relu(convs_[1]->forward(x));
  x = torch::relu(convs_[2]->forward(x));
  x = convs_[3]->forward(x);
  x = x.mean({2, 3});
  x = 0.01 * x.view({-1, num_frames_, 1, 6});
  return {x.slice(3, 0, 3), x.slice(3, 3, 6)};
}

}  // namespace scat
