#include "trainer/adversarial/perturbation.h"

#include <torch/torch.h>

#include <cmath>
#include <limits>

namespace scat::adversarial {

double EpsilonAt(double epsilon_640x192, int width, int height) {
  return epsilon_640x192 * std::sqrt(static_cast<double>(width) * height / (640.0 * 192.0));
}

Perturbed ProjectPerturbation(const torch::Tensor& x0, const torch::Tensor& delta, double epsilon) {
  const int64_t n = x0.size(0);
  torch::Tensor eta;
  torch::Tensor reachable;
  {
    torch::NoGradGuard no_grad;
    const auto x = x0.detach().reshape({n, -1}).to(torch::kDouble);
    const auto d = delta.detach().reshape({n, -1}).to(torch::kDouble);
    const double inf = std::numeric_limits<double>::infinity();
    // Distance to the bound each element moves towards, its saturation point and its final share.
    const auto room = torch::where(d > 0, 1.0 - x, torch::where(d < 0, x, torch::zeros_like(x)));
    const auto t = torch::where(d != 0, room / d.abs(), torch::full_like(x, inf));
    auto [ts, order] = t.sort(1);
    const auto d2 = d.square().gather(1, order);
    const auto c = room.square().gather(1, order);
    const auto suffix = d2.flip(1).cumsum(1).flip(1);  // S_k = Σ_{i≥k} δᵢ²
    const auto prefix = c.cumsum(1) - c;               // C_k = Σ_{i<k} cᵢ
    // f at the k-th saturation point; +∞ past the last element that moves.
    const auto finite = torch::isfinite(ts);
    const auto f = torch::where(finite, ts.square() * suffix + prefix, torch::full_like(ts, inf));
    const double eps2 = epsilon * epsilon;
    const auto before = (f >= eps2).to(torch::kLong).cumsum(1) == 0;
    const auto k = before.sum(1).clamp_max(x.size(1) - 1).unsqueeze(1);  // first k with f_k ≥ ε²
    const auto s_k = suffix.gather(1, k).squeeze(1);
    const auto c_k = prefix.gather(1, k).squeeze(1);
    reachable = (before.sum(1) < x.size(1)) & (s_k > 0);
    const auto solved = ((eps2 - c_k).clamp_min(0) / s_k.clamp_min(1e-300)).sqrt();
    // Unreachable: the largest finite saturation point saturates every moving element.
    const auto saturate = torch::where(finite, ts, torch::zeros_like(ts)).amax(1);
    eta = torch::where(reachable, solved, saturate);
  }
  std::vector<int64_t> shape(static_cast<size_t>(x0.dim()), 1);
  shape[0] = n;
  const auto scale = eta.to(delta.scalar_type()).view(shape);
  return {torch::clamp(x0 + scale * delta, 0.0, 1.0), eta, reachable};
}

}  // namespace scat::adversarial
