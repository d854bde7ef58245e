#include "core/geometry/intrinsics.h"

namespace scat {

torch::Tensor IntrinsicsMatrix(const NormalizedIntrinsics& n, int width, int height) {
  auto K = torch::eye(4, torch::kFloat32);
  K[0][0] = n.fx * width;
  K[0][2] = n.cx * width;
  K[1][1] = n.fy * height;
  K[1][2] = n.cy * height;
  return K;
}

torch::Tensor ScaleIntrinsics(const torch::Tensor& K, int scale) {
  auto out = K.clone();
  const double f = 1.0 / static_cast<double>(1 << scale);
  out.slice(-2, 0, 2).mul_(f);
  return out;
}

}  // namespace scat
