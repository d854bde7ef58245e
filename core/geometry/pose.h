// Camera motion from the pose network's axis-angle + translation (REFERENCE §2).
// All functions are batched, differentiable and device-agnostic.
#pragma once

#include <torch/types.h>

namespace scat {

// axisangle: (B, 1, 3) or (B, 3). Rodrigues with axis = v / (‖v‖ + 1e-7). Returns (B, 4, 4).
torch::Tensor RotationFromAxisAngle(const torch::Tensor& axisangle);

// translation: (B, 1, 3) or (B, 3). Returns (B, 4, 4) with t in the last column.
torch::Tensor TranslationMatrix(const torch::Tensor& translation);

// Monodepth2's transformation_from_parameters: M = T·R, or, when invert (the source frame is
// earlier than the target), R ← Rᵀ, t ← −t and M = R·T. Returns (B, 4, 4).
torch::Tensor TransformFromParameters(const torch::Tensor& axisangle, const torch::Tensor& translation,
                                      bool invert);

}  // namespace scat
