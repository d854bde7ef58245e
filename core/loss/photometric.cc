#include "core/loss/photometric.h"

#include <torch/nn/functional.h>

namespace scat::loss {
namespace F = torch::nn::functional;

namespace {
torch::Tensor Pool3(const torch::Tensor& t) {
  return F::avg_pool2d(t, F::AvgPool2dFuncOptions(3).stride(1));
}
}  // namespace

torch::Tensor SsimError(const torch::Tensor& x_in, const torch::Tensor& y_in) {
  constexpr double kC1 = 0.01 * 0.01;
  constexpr double kC2 = 0.03 * 0.03;
  auto pad = F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReflect);
  auto x = F::pad(x_in, pad);
  auto y = F::pad(y_in, pad);
  auto mu_x = Pool3(x);
  auto mu_y = Pool3(y);
  auto sigma_x = Pool3(x * x) - mu_x * mu_x;
  auto sigma_y = Pool3(y * y) - mu_y * mu_y;
  auto sigma_xy = Pool3(x * y) - mu_x * mu_y;
  auto n = (2 * mu_x * mu_y + kC1) * (2 * sigma_xy + kC2);
  auto d = (mu_x * mu_x + mu_y * mu_y + kC1) * (sigma_x + sigma_y + kC2);
  return torch::clamp((1 - n / d) / 2, 0, 1);
}

torch::Tensor PhotometricError(const torch::Tensor& pred, const torch::Tensor& target, double ssim_weight) {
  auto l1 = (target - pred).abs().mean(1, /*keepdim=*/true);
  auto ssim = SsimError(pred, target).mean(1, /*keepdim=*/true);
  return ssim_weight * ssim + (1 - ssim_weight) * l1;
}

torch::Tensor EdgeAwareSmoothness(const torch::Tensor& disp, const torch::Tensor& image) {
  using torch::indexing::Slice;
  auto dx = [](const torch::Tensor& t) {
    return (t.index({Slice(), Slice(), Slice(), Slice(0, -1)}) - t.index({Slice(), Slice(), Slice(), Slice(1)})).abs();
  };
  auto dy = [](const torch::Tensor& t) {
    return (t.index({Slice(), Slice(), Slice(0, -1)}) - t.index({Slice(), Slice(), Slice(1)})).abs();
  };
  auto gx = dx(disp) * torch::exp(-dx(image).mean(1, true));
  auto gy = dy(disp) * torch::exp(-dy(image).mean(1, true));
  return gx.mean() + gy.mean();
}

}  // namespace scat::loss
