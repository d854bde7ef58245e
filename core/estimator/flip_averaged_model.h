// Flip averaging (Godard et al. 2017's post-processing, used by Monodepth2's evaluation with
// --post_process): the model sees each image and its mirror image in one batch; the mirror's
// disparity is flipped back and the two are blended, the plain mean in the middle and,
// within 5 % of the width of each side edge, a ramp that trusts the one whose view of that
// edge is not occluded by the image border (the disocclusion artefacts of a self-supervised
// model sit at the left edge of its disparity).
//
//   l = d(x), r = flip(d(flip(x))), u = column / (W - 1) in [0, 1]
//   m_l = 1 - clamp(20 (u - 0.05), 0, 1),  m_r = flip(m_l)
//   out = m_r · l + m_l · r + (1 - m_l - m_r) · (l + r) / 2
//
// It doubles the work of each forward. Used by scat-eval --flip-average and the server's
// model.flip_average.
//
// Thread-safety: as the wrapped model (concurrent Predict calls).
#pragma once

#include <memory>

#include "core/estimator/depth_model.h"

namespace scat {

std::unique_ptr<DepthModel> MakeFlipAveragedModel(std::shared_ptr<const DepthModel> inner);

// The blend alone: l, r (B, 1, H, W) with r already flipped back.
torch::Tensor BlendFlippedDisparities(const torch::Tensor& l, const torch::Tensor& r);

}  // namespace scat
