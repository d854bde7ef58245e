// ResNet's stem max pool (3x3, stride 2, padding 1) with a fast CPU kernel each way.
//
// LibTorch's CPU max_pool2d_with_indices takes ~60 ms forward and ~70 ms backward for one
// 4x64x96x320 activation here (three of them per 640x192 training step: depth and two pose
// encoders). This computes the same values and the same argmax (the first maximum in row-major
// window order, NaN winning, as LibTorch does), so gradients are identical too, in one pass.
//
// Applies to float32 NCHW-contiguous CPU tensors; anything else runs torch::max_pool2d.
// Thread-safety: pure function; it uses LibTorch's intra-op pool.
#pragma once

#include <torch/types.h>

namespace scat {

torch::Tensor MaxPool3x3Stride2(const torch::Tensor& x);

}  // namespace scat
