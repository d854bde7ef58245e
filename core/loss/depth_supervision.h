// Supervised depth loss for data with exact depth (TinyCity): the scale-invariant log error
// (Eigen et al. 2014) with the variance weight λ of later work (BTS, AdaBins use 0.85):
//
//   d = log(pred) − log(gt) over valid pixels (gt > 0),  L = mean(d²) − λ·mean(d)²
//
// λ = 1 ignores the global scale entirely (only relative depth is learned), λ = 0 is the plain
// squared log error; 0.85 keeps a weak pull towards the ground truth's scale. Used by the
// trainer's `supervised` mode on every decoder scale upsampled to full resolution.
//
// Thread-safety: pure function.
#pragma once

#include <torch/types.h>

namespace scat::loss {

// pred, gt: (B, 1, H, W) metres; pixels with gt ≤ 0 (or non-finite) are ignored. A batch with
// no valid pixel gives 0 (with a graph, so backward still runs).
torch::Tensor ScaleInvariantLogLoss(const torch::Tensor& pred, const torch::Tensor& gt, double lambda = 0.85);

}  // namespace scat::loss
