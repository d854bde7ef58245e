#include "core/geometry/pose.h"

namespace scat {

namespace {
torch::Tensor Flat3(const torch::Tensor& v) { return v.reshape({v.size(0), 3}); }
}  // namespace

torch::Tensor RotationFromAxisAngle(const torch::Tensor& axisangle) {
  auto v = Flat3(axisangle);
  auto angle = v.norm(2, /*dim=*/1, /*keepdim=*/true);
  auto axis = v / (angle + 1e-7);
  auto ca = torch::cos(angle).squeeze(1);
  auto sa = torch::sin(angle).squeeze(1);
  auto C = 1 - ca;
  auto x = axis.select(1, 0), y = axis.select(1, 1), z = axis.select(1, 2);
  auto xs = x * sa, ys = y * sa, zs = z * sa;
  auto xC = x * C, yC = y * C, zC = z * C;
  auto xyC = x * yC, yzC = y * zC, zxC = z * xC;
  auto zero = torch::zeros_like(x), one = torch::ones_like(x);
  auto rows = torch::stack({x * xC + ca, xyC - zs, zxC + ys, zero,
                            xyC + zs, y * yC + ca, yzC - xs, zero,
                            zxC - ys, yzC + xs, z * zC + ca, zero,
                            zero, zero, zero, one}, 1);
  return rows.view({-1, 4, 4});
}

torch::Tensor TranslationMatrix(const torch::Tensor& translation) {
  auto t = Flat3(translation);
  auto B = t.size(0);
  auto top = torch::cat({torch::eye(3, t.options()).expand({B, 3, 3}), t.unsqueeze(2)}, 2);
  auto bottom = torch::tensor({0.f, 0.f, 0.f, 1.f}, t.options()).view({1, 1, 4}).expand({B, 1, 4});
  return torch::cat({top, bottom}, 1);
}

torch::Tensor TransformFromParameters(const torch::Tensor& axisangle, const torch::Tensor& translation,
                                      bool invert) {
  auto R = RotationFromAxisAngle(axisangle);
  auto t = Flat3(translation);
  if (invert) {
    R = R.transpose(1, 2);
    t = -t;
  }
  auto T = TranslationMatrix(t);
  return invert ? torch::matmul(R, T) : torch::matmul(T, R);
}

}  // namespace scat
