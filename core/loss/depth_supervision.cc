#include "core/loss/depth_supervision.h"

#include <torch/torch.h>

namespace scat::loss {

torch::Tensor ScaleInvariantLogLoss(const torch::Tensor& pred, const torch::Tensor& gt, double lambda) {
  const auto valid = (gt > 0) & torch::isfinite(gt);
  const auto n = valid.sum();
  if (n.item<int64_t>() == 0) return (pred * 0).sum();
  const auto d = torch::where(valid, torch::log(pred.clamp_min(1e-6)) - torch::log(gt.clamp_min(1e-6)), torch::zeros_like(pred));
  const auto count = n.to(pred.scalar_type());
  const auto mean = d.sum() / count;
  return d.square().sum() / count - lambda * mean.square();
}

}  // namespace scat::loss
