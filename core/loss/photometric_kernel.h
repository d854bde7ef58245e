// The photometric error of the Monodepth2 loss as one fused CPU kernel, forward and backward:
//
//   E = w · mean_c clamp((1 − SSIM_c(x, y)) / 2, 0, 1) + (1 − w) · mean_c |y_c − x_c|
//
// with SSIM over the 3x3 means of reflection-padded planes (C1 = 0.01², C2 = 0.03²). The
// whole-tensor form (photometric.cc) runs ~30 element-wise passes over full-resolution images
// per comparison forward and ~45 backward; this kernel reads each input once per row.
//
// The forward values are those of the whole-tensor form to the bit: every product, sum and
// quotient is the same float operation in the same order (window sums row by row, left to
// right, then / 9; channel means as ((0 + a) + b) + c, then / C), and this file is built
// without floating-point contraction. The backward is the analytic gradient with respect to x
// (the same function as autograd's, up to float rounding).
//
// Inputs: float32, contiguous, CPU, H and W at least 2. The target side comes precomputed
// (PhotometricTarget): y, its reflection-padded copy (H+2, W+2), and its 3x3 mean, squared
// mean and variance (H, W). Thread-safety: pure functions; they use LibTorch's intra-op pool.
#pragma once

#include <torch/types.h>

namespace scat::loss::kernel {

struct TargetPlanes {
  torch::Tensor image, padded, mu, mu_sq, sigma;
};

// Whether the fused kernel takes these tensors (else the whole-tensor form runs): float32,
// contiguous, CPU, matching shapes, and no target plane that requires a gradient.
bool Applies(const torch::Tensor& x, const TargetPlanes& y);

// E (N, 1, H, W).
torch::Tensor Forward(const torch::Tensor& x, const TargetPlanes& y, double ssim_weight);

// dL/dx (N, C, H, W) for dL/dE = grad (N, 1, H, W).
torch::Tensor Backward(const torch::Tensor& x, const TargetPlanes& y, double ssim_weight, const torch::Tensor& grad);

}  // namespace scat::loss::kernel
