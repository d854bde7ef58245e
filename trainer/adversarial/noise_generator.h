// NoiseGenerator g_φ: the adversarial noise model of SCAT (REFERENCE §1, after Rusak et al.
// 2020). Input z ~ N(0, 1) with the image's shape; four 1x1 convolutions C → h → h → h → C
// with ReLU between them, plus z (residual): δ = z + f(z). Weights start N(0, 0.01), biases 0,
// so a fresh generator emits (nearly) white noise and learns its colour/structure mix.
//
// The image-conditioned variant sees [z, x] (2C channels in) and can shape δ by the image
// (e.g. darker noise on bright sky); it is an option, not the paper's model.
//
// The parameters are four weights "w0".."w3" (out, in, 1, 1) and biases "b0".."b3", and
// ApplyGenerator runs them as plain tensors, so a history-buffer snapshot is a list of
// tensors (no module clone, no random draws).
//
// ε is not enforced here: ProjectPerturbation (perturbation.h) scales δ per sample.
//
// Thread-safety: a torch::nn::Module (one training thread).
#pragma once

#include <torch/nn.h>

#include <vector>

namespace scat::adversarial {

struct NoiseGeneratorOptions {
  // Image channels. Default: 3 (RGB).
  int channels = 3;
  // Width of the hidden 1x1 convolutions. Default: 20 (Rusak et al.).
  int hidden = 20;
  // Condition on the image: input [z, x]. Default: false (noise only, as the paper).
  bool image_conditioned = false;
  // Standard deviation of the initial weights. Default: 0.01.
  double init_std = 0.01;
};

// δ from the generator's parameters in parameters() order (w0, b0, w1, b1, w2, b2, w3, b3).
// z, x: (N, C, H, W); x is used only when image-conditioned.
torch::Tensor ApplyGenerator(const std::vector<torch::Tensor>& params, bool image_conditioned, const torch::Tensor& z,
                             const torch::Tensor& x);

class NoiseGeneratorImpl : public torch::nn::Module {
 public:
  explicit NoiseGeneratorImpl(NoiseGeneratorOptions options = {});
  // Returns δ (N, C, H, W), unbounded.
  torch::Tensor forward(const torch::Tensor& z, const torch::Tensor& x = {});
  const NoiseGeneratorOptions& options() const { return options_; }

 private:
  NoiseGeneratorOptions options_;
};
TORCH_MODULE(NoiseGenerator);

}  // namespace scat::adversarial
