// Supervised pose loss for data with exact camera poses (TinyCity's poses.txt): the pose
// network's target → source transform against the exact one,
//
//   L = mean |t̂ − t|₁ + rotation_weight · mean |R̂ − R|₁
//
// over the batch and the 3 translation / 9 rotation entries, translations in metres. Driving
// rotates the camera by hundredths of a radian between frames while it moves by about a metre,
// so the rotation entries get a weight (default 10) to count at all. Used by the trainer's
// `supervised` mode with loss.pose_weight > 0, to pre-train the pose network before
// self-supervised training on real video (a random pose network is what made self-supervised
// fine-tuning of a supervised depth network collapse).
//
// Thread-safety: pure function.
#pragma once

#include <torch/types.h>

namespace scat::loss {

struct PoseLossTerms {
  torch::Tensor total;        // translation + rotation_weight · rotation
  torch::Tensor translation;  // mean |t̂ − t|₁, metres
  torch::Tensor rotation;     // mean |R̂ − R|₁
};

// predicted, exact: (B, 4, 4) rigid transforms. INVALID_ARGUMENT-style c10::Error (TORCH_CHECK)
// when the shapes differ or are not (B, 4, 4).
PoseLossTerms PoseSupervisionLoss(const torch::Tensor& predicted, const torch::Tensor& exact,
                                  double rotation_weight = 10.0);

}  // namespace scat::loss
