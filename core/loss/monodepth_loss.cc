#include "core/loss/monodepth_loss.h"

#include <torch/nn/functional.h>
#include <torch/torch.h>

#include "core/geometry/warp.h"
#include "core/loss/photometric.h"
#include "core/model/disp_to_depth.h"

namespace scat::loss {
namespace F = torch::nn::functional;

torch::Tensor IdentityErrors(const PhotometricTarget& target, const std::vector<torch::Tensor>& sources) {
  std::vector<torch::Tensor> errors;
  errors.reserve(sources.size());
  for (const auto& s : sources) errors.push_back(PhotometricError(s, target));
  return torch::cat(errors, 1);
}

LossOutput MonodepthLoss(const LossInputs& in, const MonodepthLossOptions& options) {
  const int64_t height = in.target.size(2), width = in.target.size(3);
  const int64_t num_sources = static_cast<int64_t>(in.sources.size());
  LossOutput out;
  std::shared_ptr<const LossShared> shared = in.shared;
  if (!shared) {
    auto made = std::make_shared<LossShared>(in.target);
    if (options.automask) {
      made->identity_errors = IdentityErrors(made->target, in.sources);
      made->identity = made->identity_errors;
      if (options.identity_noise > 0) made->identity = made->identity + torch::randn_like(made->identity) * options.identity_noise;
    }
    made->rays = CameraRays(in.inv_K, in.target.size(0), height, width, in.target.options());
    shared = made;
  }
  TORCH_CHECK(!options.automask || shared->identity.defined(), "LossInputs::shared holds no identity errors");
  const PhotometricTarget& target = shared->target;
  const torch::Tensor& identity = shared->identity;
  if (options.keep_maps) out.identity = shared->identity_errors;
  out.shared = shared;
  torch::Tensor total = torch::zeros({}, in.target.options());
  for (int s = 0; s < options.num_scales; ++s) {
    auto disp = F::interpolate(in.disparities[s], F::InterpolateFuncOptions()
                                                      .size(std::vector<int64_t>{height, width})
                                                      .mode(torch::kBilinear)
                                                      .align_corners(false));
    auto depth = DispToDepth(disp, options.min_depth, options.max_depth).depth;
    auto points = BackprojectRays(depth, shared->rays);
    std::vector<torch::Tensor> errors;
    for (int64_t i = 0; i < num_sources; ++i) {
      auto grid = Project3D(points, in.K, in.transforms[i], static_cast<int>(height), static_cast<int>(width));
      auto warped = SampleWithGrid(in.sources[i], grid);
      errors.push_back(PhotometricError(warped, target));
      if (options.keep_maps && s == 0) out.warped.push_back(warped);
    }
    auto reprojection = torch::cat(errors, 1);
    if (options.keep_maps && s == 0) out.reprojection = reprojection;

    ScaleLoss scale;
    torch::Tensor minimum;
    if (options.automask) {
      auto [values, idx] = torch::cat({identity, reprojection}, 1).min(1);
      minimum = values;
      scale.identity_fraction = (idx < num_sources).to(torch::kFloat).mean().item<double>();
    } else {
      minimum = std::get<0>(reprojection.min(1));
    }
    scale.min_reprojection = minimum.mean();
    const auto& disp_s = in.disparities[s];
    auto norm_disp = disp_s / (disp_s.mean({2, 3}, /*keepdim=*/true) + 1e-7);
    scale.smoothness = EdgeAwareSmoothness(norm_disp, in.target_pyramid[s]);
    scale.loss = scale.min_reprojection + options.smoothness_weight * scale.smoothness / std::pow(2.0, s);
    total = total + scale.loss;
    out.scales.push_back(std::move(scale));
  }
  out.total = total / options.num_scales;
  return out;
}

}  // namespace scat::loss
