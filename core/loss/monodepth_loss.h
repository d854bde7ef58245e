// The Monodepth2 self-supervised loss (REFERENCE §2), as one function of tensors:
//
//   for each scale s: upsample disp_s bilinearly to full resolution → depth → warp every
//   source frame into the target view → photometric errors (B, S, H, W); identity errors of
//   the unwarped sources (+ tie-break noise) enter the same per-pixel minimum (auto-masking);
//   loss_s = mean(min) + smoothness_weight · smooth(disp_s / mean(disp_s), I_t at scale s) / 2^s
//   total = mean over scales.
//
// The images the error compares are always the ones given here: the SCAT trainer passes the
// clean target and clean sources with disparities and transforms predicted from perturbed
// inputs (REFERENCE §1, "targets stay clean").
//
// Thread-safety: pure function of its inputs (the noise draws from LibTorch's default generator).
#pragma once

#include <torch/types.h>

#include <memory>
#include <vector>

#include "core/loss/photometric.h"

namespace scat::loss {

struct MonodepthLossOptions {
  // Number of decoder scales used (disparities[0..num_scales-1]). Default: 4.
  int num_scales = 4;
  // Auto-masking: identity errors of the unwarped sources join the minimum. Default: true.
  bool automask = true;
  // Standard deviation of the tie-break noise added to the identity errors; 0 disables it
  // (the reference data has none). Default: 1e-5 (Monodepth2).
  double identity_noise = 1e-5;
  // Edge-aware smoothness weight at scale 0 (divided by 2^s at scale s). Default: 1e-3.
  double smoothness_weight = 1e-3;
  // disp_to_depth range. Defaults: 0.1 and 100 (metres, up to scale).
  double min_depth = 0.1;
  double max_depth = 100.0;
  // Keep the scale-0 maps (warped images, error maps) in the output. Default: false.
  bool keep_maps = false;
};

// What MonodepthLoss derives from the target and sources alone (not from the predictions):
// the target's SSIM statistics, the identity errors with their tie-break noise, and the camera
// rays inv_K·pixel. Two losses over the same clean frames (SCAT's clean and adversarial
// branches, REFERENCE §1) compute it once: the first loss returns it (LossOutput::shared),
// the second takes it (LossInputs::shared) and then draws no identity noise of its own.
struct LossShared {
  explicit LossShared(const torch::Tensor& target) : target(target) {}
  PhotometricTarget target;
  torch::Tensor identity_errors;  // (B, S, H, W); undefined without auto-masking
  torch::Tensor identity;         // the same with the tie-break noise (what the minimum sees)
  torch::Tensor rays;      // (B, 3, H·W)
};

struct LossInputs {
  // I_t (B, 3, H, W) in [0, 1]: what every warped source is compared with.
  torch::Tensor target;
  // I_t at each scale (B, 3, H/2^s, W/2^s) for the smoothness term; [0] may be `target`.
  std::vector<torch::Tensor> target_pyramid;
  // Source frames I_t' (B, 3, H, W), and for each the target→source transform (B, 4, 4).
  std::vector<torch::Tensor> sources;
  std::vector<torch::Tensor> transforms;
  // Full-resolution intrinsics (B, 4, 4) or (4, 4) and their inverse.
  torch::Tensor K, inv_K;
  // Sigmoid disparities per scale (B, 1, H/2^s, W/2^s).
  std::vector<torch::Tensor> disparities;
  // From an earlier loss over the same target, sources and intrinsics (null: computed here).
  std::shared_ptr<const LossShared> shared;
};

struct ScaleLoss {
  torch::Tensor loss;              // scalar, differentiable
  torch::Tensor min_reprojection;  // scalar: mean of the per-pixel minimum
  torch::Tensor smoothness;        // scalar, before weighting
  double identity_fraction = 0;    // share of pixels where an identity error was the minimum
};

struct LossOutput {
  torch::Tensor total;  // scalar, differentiable
  std::vector<ScaleLoss> scales;
  // With keep_maps, at scale 0: warped sources (B, 3, H, W) each, and the error maps
  // (B, S, H, W), channels in source order.
  std::vector<torch::Tensor> warped;
  torch::Tensor reprojection, identity;
  // What this loss derived from its frames alone, for a second loss over the same frames.
  std::shared_ptr<const LossShared> shared;
};

// Shapes must agree (sources.size() == transforms.size() ≥ 1, num_scales disparities and
// pyramid levels); LibTorch raises c10::Error otherwise.
LossOutput MonodepthLoss(const LossInputs& in, const MonodepthLossOptions& options = {});

// Identity errors of the unwarped sources against the target (B, S, H, W), without noise;
// shared by loss branches that compare the same clean frames.
torch::Tensor IdentityErrors(const PhotometricTarget& target, const std::vector<torch::Tensor>& sources);

}  // namespace scat::loss
