// Reference noise families for the adversarial probe (scat.probe_noise): how hard is the
// adversarial loss under noise of norm ε that nobody optimised, shaped in ways the paper's
// generator can or cannot produce? The generator (noise_generator.h) maps per-pixel i.i.d.
// z through 1x1 convolutions, so whatever it learns its δ stays spatially white: it can
// only mix colours and reshape the per-element distribution. These families span what lies
// inside and outside that reach:
//
//   white     z ~ N(0, 1) per element (the reference every ratio is taken against)
//   grey      one N(0, 1) value per pixel, the same in every channel (inside the reach)
//   shift     one N(0, 1) colour per frame, constant over the image (a bias of the
//             generator's last layer: inside the reach)
//   low8      N(0, 1) on a grid 8x coarser, bilinearly upsampled (spatially correlated:
//             outside the reach)
//   low32     the same, 32x coarser (blobs of about the size of a car at 128x64)
//   gradient  ∂L/∂x at the clean inputs: the first-order steepest ascent under an L2
//             bound (an upper reference; needs the caller's gradient)
//
// Every δ is projected to ‖Ĩ − x‖₂ = ε by ProjectPerturbation, as the generator's is.
//
// Thread-safety: pure functions (they draw from LibTorch's global generator).
#pragma once

#include <torch/types.h>

#include <string>
#include <vector>

#include "core/util/status.h"

namespace scat::adversarial {

// The families in the order above.
const std::vector<std::string>& ProbeNoiseFamilies();

// Parses "white,low8,gradient" (comma-separated, no blanks needed; "white" is added first
// when missing, since every ratio is taken against it). INVALID_ARGUMENT names an unknown
// family or a repeated one.
StatusOr<std::vector<std::string>> ParseProbeNoise(const std::string& list);

// δ of family `family` for frames x (N, C, H, W). `gradient` (x's shape) is used by
// "gradient" only and must then be defined. INVALID_ARGUMENT for an unknown family or a
// missing gradient.
StatusOr<torch::Tensor> ProbeNoise(const std::string& family, const torch::Tensor& x,
                                   const torch::Tensor& gradient = {});

// Median-scaled abs_rel of a batch's disparities against its depth ground truth, the mean
// over the samples (metrics::EvaluateDisparity per sample: no Eigen crop, 1e-3–80 m; depth
// = 1 / disparity, so any disparity scaling cancels). disp (B, 1, h, w) at any size, gt (B,
// 1, H, W) metres with 0 = none. INVALID_ARGUMENT when a sample has no valid ground truth.
StatusOr<double> BatchAbsRel(const torch::Tensor& disp, const torch::Tensor& gt);

}  // namespace scat::adversarial
