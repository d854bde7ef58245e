// View synthesis for self-supervised depth (REFERENCE §2): back-project a depth map with K⁻¹,
// move the points with T, project with K, sample the source image with grid_sample
// (border padding, align_corners = true, the convention Monodepth2 was written for).
//
// Batched, differentiable and device-agnostic: tensors may live on any device; intermediate
// pixel grids are built on the input's device.
#pragma once

#include <torch/types.h>

namespace scat {

// depth: (B, 1, H, W); inv_K: (B, 4, 4) or (4, 4). Returns camera points (B, 4, H·W), the
// last row ones.
torch::Tensor BackprojectDepth(const torch::Tensor& depth, const torch::Tensor& inv_K);

// The two halves of BackprojectDepth, for callers that back-project several depth maps of one
// size and camera (the loss's four scales, and the clean and adversarial branches):
// CameraRays = inv_K[:3, :3] · (x, y, 1) per pixel, (B, 3, H·W); BackprojectRays(depth, rays)
// gives exactly BackprojectDepth(depth, inv_K) (the same operations on the same values).
torch::Tensor CameraRays(const torch::Tensor& inv_K, int64_t batch, int64_t height, int64_t width,
                         const torch::TensorOptions& options);
torch::Tensor BackprojectRays(const torch::Tensor& depth, const torch::Tensor& rays);

// points: (B, 4, H·W); K: (B, 4, 4) or (4, 4); T: (B, 4, 4). Returns the normalised sampling
// grid (B, H, W, 2) in [−1, 1] (x then y), with pix = xy / (z + 1e-7).
torch::Tensor Project3D(const torch::Tensor& points, const torch::Tensor& K, const torch::Tensor& T,
                        int height, int width);

// The whole-tensor form of Project3D, which runs on any device. Project3D computes the same
// grid (to the bit: the same matmul, then the same float operations per pixel) in one pass on
// the CPU, with a hand-written backward, and falls back to this elsewhere.
torch::Tensor Project3DTensors(const torch::Tensor& points, const torch::Tensor& K, const torch::Tensor& T,
                               int height, int width);

// grid_sample(source, grid) with border padding and align_corners = true.
torch::Tensor SampleWithGrid(const torch::Tensor& source, const torch::Tensor& grid);

// Warps `source` (B, C, H, W) into the target view given the target's depth (B, 1, H, W) and
// the target→source transform T: SampleWithGrid(source, Project3D(Backproject(depth))).
torch::Tensor WarpImage(const torch::Tensor& source, const torch::Tensor& depth, const torch::Tensor& T,
                        const torch::Tensor& K, const torch::Tensor& inv_K);

}  // namespace scat
