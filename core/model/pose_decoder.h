// Monodepth2's pose decoder (REFERENCE §2): squeeze 1x1 -> 3x3 -> 3x3 -> 1x1 to 6 values per
// predicted frame, spatial mean, x0.01. Parameter names `net.{0..3}` as in Monodepth2.
#pragma once

#include <torch/nn.h>

#include <vector>

namespace scat {

class PoseDecoderImpl : public torch::nn::Module {
 public:
  // Monodepth2 defaults: one input feature map, predictions for 2 frames (only the first is used).
  explicit PoseDecoderImpl(int encoder_channels, int num_frames_to_predict_for = 2);

  // features: the pose encoder's f0..f4 (only f4 is used). Returns {axisangle, translation},
  // each (B, num_frames, 1, 3).
  std::pair<torch::Tensor, torch::Tensor> forward(const std::vector<torch::Tensor>& features);

  torch::nn::ModuleList net{nullptr};

 private:
  int num_frames_;
  std::array<torch::nn::Conv2d, 4> convs_{nullptr, nullptr, nullptr, nullptr};
};
TORCH_MODULE(PoseDecoder);

}  // namespace scat
