// Photometric pieces of the Monodepth2 loss (REFERENCE §2):
//
//   SsimError(x, y)        = clamp((1 − SSIM(x, y)) / 2, 0, 1) per channel, SSIM over 3x3
//                            average pooling of reflection-padded inputs, C1 = 0.01², C2 = 0.03²
//                            (the 3x3 mean runs as whole-tensor adds with its own adjoint as
//                            the backward pass: the same values as avg_pool2d, to the bit, in
//                            a fraction of its CPU time)
//   PhotometricError(p, t) = 0.85 · mean_c SsimError + 0.15 · mean_c |p − t|      (B, 1, H, W)
//   EdgeAwareSmoothness(d, I): mean |∂x d| e^{−mean_c |∂x I|} + mean |∂y d| e^{−mean_c |∂y I|}
//
// Batched, differentiable, device-following. Inputs are float (B, C, H, W); no checks beyond
// LibTorch's own (callers are the loss and the trainer, which build matching shapes).
#pragma once

#include <torch/types.h>

#include "core/loss/photometric_kernel.h"

namespace scat::loss {

// Weight of the SSIM term in PhotometricError (the L1 term gets 1 − this).
inline constexpr double kSsimWeight = 0.85;

// The parts of SSIM that depend on the target alone (its padded image, local mean and
// variance), computed once and shared by every comparison against that target: Monodepth2
// compares 2 sources x 4 scales plus the 2 identity maps against one target frame.
// Differentiable with respect to the target like the rest.
class PhotometricTarget {
 public:
  explicit PhotometricTarget(const torch::Tensor& target);
  const torch::Tensor& image() const { return planes_.image; }
  // The target, padded, and its window mean, squared mean and variance.
  const kernel::TargetPlanes& planes() const { return planes_; }

 private:
  kernel::TargetPlanes planes_;
};

torch::Tensor SsimError(const torch::Tensor& x, const PhotometricTarget& y);
torch::Tensor SsimError(const torch::Tensor& x, const torch::Tensor& y);

torch::Tensor PhotometricError(const torch::Tensor& pred, const PhotometricTarget& target,
                               double ssim_weight = kSsimWeight);
torch::Tensor PhotometricError(const torch::Tensor& pred, const torch::Tensor& target,
                               double ssim_weight = kSsimWeight);
// The whole-tensor form of PhotometricError, which runs on any device. PhotometricError uses
// the fused CPU kernel (photometric_kernel.h: the same values to the bit, one pass) for
// float32 CPU tensors (views are copied to contiguous first) and a target that needs no
// gradient, and this otherwise.
torch::Tensor PhotometricErrorTensors(const torch::Tensor& pred, const PhotometricTarget& target,
                                      double ssim_weight = kSsimWeight);

// `disp` (B, 1, H, W), `image` (B, C, H, W) at the same size. Returns a scalar.
torch::Tensor EdgeAwareSmoothness(const torch::Tensor& disp, const torch::Tensor& image);

}  // namespace scat::loss
