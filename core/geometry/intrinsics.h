// Pinhole intrinsics as 4x4 matrices (Monodepth2's convention, so K and K⁻¹ multiply
// homogeneous camera points directly).
#pragma once

#include <torch/types.h>

namespace scat {

// Normalised intrinsics (fractions of width/height) of one camera.
struct NormalizedIntrinsics {
  // Defaults: Monodepth2's KITTI values fx 0.58, fy 1.92, cx 0.5, cy 0.5.
  double fx = 0.58;
  double fy = 1.92;
  double cx = 0.5;
  double cy = 0.5;
};

// 4x4 K for an image of width x height: first row × width, second × height.
torch::Tensor IntrinsicsMatrix(const NormalizedIntrinsics& n, int width, int height);

// K at pyramid scale s: the first two rows of K divided by 2^s.
torch::Tensor ScaleIntrinsics(const torch::Tensor& K, int scale);

}  // namespace scat
