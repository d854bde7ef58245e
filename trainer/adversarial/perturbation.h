// The adversarial input of SCAT: Ĩ = clip(x0 + η·δ, 0, 1) with η > 0 chosen per sample so that
// ‖Ĩ − x0‖₂ = ε exactly (REFERENCE §1). The norm after clipping is piecewise in η: element i
// grows as η²δᵢ² until it saturates at tᵢ = (distance to the bound it moves towards)/|δᵢ| and
// stays at that distance² afterwards. On each interval between saturation points
// f(η) = η²·S_k + C_k, so η is found in closed form (no bisection): by growing the saturated
// set from η₀ = ε/‖δ‖ (a few vectorised passes, exact once the set stops growing) or, for a
// sample that needs more than `max_passes`, by sorting the tᵢ. When even full
// saturation is below ε, the output is the saturated image (every element with δᵢ ≠ 0 at
// its bound) and `reachable` is false for that sample.
//
// η is computed without gradient; the output is differentiable in δ (the generator's
// gradient flows through the un-saturated elements).
//
// Thread-safety: pure functions.
#pragma once

#include <torch/types.h>

namespace scat::adversarial {

// ε at width x height for ε given at the paper's 640x192x3: scaled by sqrt(pixels/122880) so
// that the per-element RMS stays the same (REFERENCE §1 decision). 135 → 67.5 at 320x96.
double EpsilonAt(double epsilon_640x192, int width, int height);

struct Perturbed {
  torch::Tensor images;     // (N, ...) in [0, 1]
  torch::Tensor eta;        // (N) double, the scale found
  torch::Tensor reachable;  // (N) bool: the norm is exactly ε
};

// x0 (N, ...) in [0, 1]; delta with x0's shape; epsilon ≥ 0. Per sample along dim 0.
// max_passes: growing passes before the sort takes over (0: sort only; tests compare both).
Perturbed ProjectPerturbation(const torch::Tensor& x0, const torch::Tensor& delta, double epsilon,
                              int max_passes = 32);

}  // namespace scat::adversarial
