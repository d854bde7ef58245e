#include "core/loss/pose_supervision.h"

#include <torch/torch.h>

namespace scat::loss {

PoseLossTerms PoseSupervisionLoss(const torch::Tensor& predicted, const torch::Tensor& exact, double rotation_weight) {
  TORCH_CHECK(predicted.dim() == 3 && predicted.size(1) == 4 && predicted.size(2) == 4,
              "PoseSupervisionLoss: predicted must be (B, 4, 4), got ", predicted.sizes());
  TORCH_CHECK(exact.sizes() == predicted.sizes(), "PoseSupervisionLoss: exact ", exact.sizes(), " differs from predicted ",
              predicted.sizes());
  using torch::indexing::Slice;
  PoseLossTerms out;
  const auto e = exact.to(predicted.dtype());
  out.translation = (predicted.index({Slice(), Slice(0, 3), 3}) - e.index({Slice(), Slice(0, 3), 3})).abs().mean();
  out.rotation = (predicted.index({Slice(), Slice(0, 3), Slice(0, 3)}) - e.index({Slice(), Slice(0, 3), Slice(0, 3)})).abs().mean();
  out.total = out.translation + rotation_weight * out.rotation;
  return out;
}

}  // namespace scat::loss
