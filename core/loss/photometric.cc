#include "core/loss/photometric.h"

#include <torch/autograd.h>
#include <torch/nn/functional.h>

namespace scat::loss {
namespace F = torch::nn::functional;

namespace {
constexpr double kC1 = 0.01 * 0.01;
constexpr double kC2 = 0.03 * 0.03;

// Mean over each valid 3x3 window (output 2 smaller in H and W), summed over views in the
// order of LibTorch's own CPU avg_pool2d (row by row, left to right, then / 9), so that the
// values agree to the bit with avg_pool2d and with the original Monodepth2 (the loss parity
// test compares near-ties of identity and reprojection errors).
torch::Tensor WindowMean3(const torch::Tensor& t) {
  const int64_t h = t.size(2) - 2, w = t.size(3) - 2;
  torch::Tensor sum;
  for (int64_t i = 0; i < 3; ++i) {
    for (int64_t j = 0; j < 3; ++j) {
      auto view = t.slice(2, i, i + h).slice(3, j, j + w);
      sum = sum.defined() ? sum.add_(view) : view.clone();
    }
  }
  return sum.div_(9);
}

// avg_pool2d(kernel 3, stride 1, no padding) as an autograd function (the CPU kernel of
// avg_pool2d and its backward are scalar loops: several times slower than these whole-tensor
// adds). The adjoint of a valid correlation with a constant kernel is the full correlation
// with it: the gradient zero-padded by 2, window-averaged.
class Mean3 : public torch::autograd::Function<Mean3> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext*, const torch::Tensor& x) { return WindowMean3(x); }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext*, torch::autograd::tensor_list grad) {
    return {WindowMean3(F::pad(grad[0], F::PadFuncOptions({2, 2, 2, 2})))};
  }
};

torch::Tensor Pool3(const torch::Tensor& t) { return Mean3::apply(t); }

// The fused kernel as an autograd function of the prediction (the target planes are constants).
class FusedPhotometricError : public torch::autograd::Function<FusedPhotometricError> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& pred,
                               const torch::Tensor& image, const torch::Tensor& padded, const torch::Tensor& mu,
                               const torch::Tensor& mu_sq, const torch::Tensor& sigma, double ssim_weight) {
    const kernel::TargetPlanes t{image, padded, mu, mu_sq, sigma};
    ctx->save_for_backward({pred, image, padded, mu, mu_sq, sigma});
    ctx->saved_data["ssim_weight"] = ssim_weight;
    return kernel::Forward(pred, t, ssim_weight);
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx, torch::autograd::tensor_list grad) {
    const auto s = ctx->get_saved_variables();
    const kernel::TargetPlanes t{s[1], s[2], s[3], s[4], s[5]};
    auto dx = kernel::Backward(s[0], t, ctx->saved_data["ssim_weight"].toDouble(), grad[0]);
    return {dx, torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

torch::Tensor ReflectPad1(const torch::Tensor& t) {
  return F::pad(t, F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReflect));
}
}  // namespace

PhotometricTarget::PhotometricTarget(const torch::Tensor& target) {
  planes_.image = target.device().is_cpu() ? target.contiguous() : target;  // the fused kernel reads it whole
  planes_.padded = ReflectPad1(target);
  planes_.mu = Pool3(planes_.padded);
  planes_.mu_sq = planes_.mu * planes_.mu;
  planes_.sigma = Pool3(planes_.padded * planes_.padded) - planes_.mu_sq;
}

// The expression order is the original's (every product and sum associated the same way), for
// the bit-level agreement above.
torch::Tensor SsimError(const torch::Tensor& x_in, const PhotometricTarget& y) {
  auto x = ReflectPad1(x_in);
  auto mu_x = Pool3(x);
  auto sigma_x = Pool3(x * x) - mu_x * mu_x;
  const auto& t = y.planes();
  auto sigma_xy = Pool3(x * t.padded) - mu_x * t.mu;
  auto n = (2 * mu_x * t.mu + kC1) * (2 * sigma_xy + kC2);
  auto d = (mu_x * mu_x + t.mu_sq + kC1) * (sigma_x + t.sigma + kC2);
  return torch::clamp((1 - n / d) / 2, 0, 1);
}

torch::Tensor SsimError(const torch::Tensor& x, const torch::Tensor& y) { return SsimError(x, PhotometricTarget(y)); }

torch::Tensor PhotometricErrorTensors(const torch::Tensor& pred, const PhotometricTarget& target, double ssim_weight) {
  auto l1 = (target.image() - pred).abs().mean(1, /*keepdim=*/true);
  auto ssim = SsimError(pred, target).mean(1, /*keepdim=*/true);
  return ssim_weight * ssim + (1 - ssim_weight) * l1;
}

torch::Tensor PhotometricError(const torch::Tensor& pred, const PhotometricTarget& target, double ssim_weight) {
  const auto& t = target.planes();
  auto x = pred.device().is_cpu() ? pred.contiguous() : pred;  // sources are views into the batch
  if (!kernel::Applies(x, t)) return PhotometricErrorTensors(pred, target, ssim_weight);
  return FusedPhotometricError::apply(x, t.image, t.padded, t.mu, t.mu_sq, t.sigma, ssim_weight);
}

torch::Tensor PhotometricError(const torch::Tensor& pred, const torch::Tensor& target, double ssim_weight) {
  return PhotometricError(pred, PhotometricTarget(target), ssim_weight);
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
