#include "trainer/adversarial/perturbation.h"

#include <torch/torch.h>

#include <cmath>
#include <limits>

namespace scat::adversarial {

double EpsilonAt(double epsilon_640x192, int width, int height) {
  return epsilon_640x192 * std::sqrt(static_cast<double>(width) * height / (640.0 * 192.0));
}

namespace {

// The exact η of rows where ε is reachable, by sorting the saturation points: f(η) = Σᵢ min(η²δᵢ², cᵢ)
// is piecewise quadratic between them, so the first point with f ≥ ε² names the piece.
torch::Tensor SolveBySort(const torch::Tensor& t, const torch::Tensor& d2, const torch::Tensor& c, double eps2) {
  auto [ts, order] = t.sort(1);
  const auto suffix = d2.gather(1, order).flip(1).cumsum(1).flip(1);  // S_k = Σ_{i≥k} δᵢ²
  const auto sorted_c = c.gather(1, order);
  const auto prefix = sorted_c.cumsum(1) - sorted_c;  // C_k = Σ_{i<k} cᵢ
  const double inf = std::numeric_limits<double>::infinity();
  const auto f = torch::where(torch::isfinite(ts), ts.square() * suffix + prefix, torch::full_like(ts, inf));
  const auto before = (f >= eps2).to(torch::kLong).cumsum(1) == 0;
  const auto k = before.sum(1).clamp_max(t.size(1) - 1).unsqueeze(1);  // first k with f_k ≥ ε²
  const auto s_k = suffix.gather(1, k).squeeze(1);
  const auto c_k = prefix.gather(1, k).squeeze(1);
  return ((eps2 - c_k).clamp_min(0) / s_k.clamp_min(1e-300)).sqrt();
}

}  // namespace

Perturbed ProjectPerturbation(const torch::Tensor& x0, const torch::Tensor& delta, double epsilon, int max_passes) {
  const int64_t n = x0.size(0);
  torch::Tensor eta;
  torch::Tensor reachable;
  {
    torch::NoGradGuard no_grad;
    const auto x = x0.detach().reshape({n, -1}).to(torch::kDouble);
    const auto d = delta.detach().reshape({n, -1}).to(torch::kDouble);
    const double inf = std::numeric_limits<double>::infinity();
    // Distance to the bound each element moves towards, its saturation point t (η at which it
    // reaches the bound) and its largest share c of the squared norm.
    const auto room = torch::where(d > 0, 1.0 - x, torch::where(d < 0, x, torch::zeros_like(x)));
    const auto t = torch::where(d != 0, room / d.abs(), torch::full_like(x, inf));
    const auto d2 = d.square();
    const auto c = room.square() * (d != 0);
    const double eps2 = epsilon * epsilon;
    // Reachable iff saturating every moving element gives at least ε².
    reachable = (c.sum(1) >= eps2) & (d2.sum(1) > 0);
    // The exact η by growing the saturated set: from η₀ = ε/‖δ‖ (≤ η*, since saturation only
    // lowers the norm), η_{k+1} solves ε² = Σ_{t ≤ η_k} c + η² Σ_{t > η_k} δ²; the sequence rises
    // and stays ≤ η* (that sum bounds f from above), and once no element saturates between η_k
    // and η_{k+1}, η_{k+1} is η* exactly. A few passes over the row, no sort; rows that need
    // more than max_passes fall back to the sort.
    auto current = (eps2 / d2.sum(1).clamp_min(1e-300)).sqrt();
    auto saturated = t <= current.unsqueeze(1);
    torch::Tensor done = reachable.logical_not();
    for (int pass = 0; pass < max_passes; ++pass) {
      const auto c_sat = (c * saturated).sum(1);
      const auto s_free = (d2 * saturated.logical_not()).sum(1);
      current = ((eps2 - c_sat).clamp_min(0) / s_free.clamp_min(1e-300)).sqrt();
      const auto next = t <= current.unsqueeze(1);
      done = (next == saturated).all(1) | reachable.logical_not();
      saturated = next;
      if (done.all().item<bool>()) break;
    }
    eta = current;
    if (!done.all().item<bool>()) {
      const auto rows = done.logical_not().nonzero().squeeze(1);
      eta = eta.index_put({rows}, SolveBySort(t.index_select(0, rows), d2.index_select(0, rows), c.index_select(0, rows), eps2));
    }
    // Unreachable: the largest finite saturation point saturates every moving element.
    const auto saturate = torch::where(torch::isfinite(t), t, torch::zeros_like(t)).amax(1);
    eta = torch::where(reachable, eta, saturate);
  }
  std::vector<int64_t> shape(static_cast<size_t>(x0.dim()), 1);
  shape[0] = n;
  const auto scale = eta.to(delta.scalar_type()).view(shape);
  return {torch::clamp(x0 + scale * delta, 0.0, 1.0), eta, reachable};
}

}  // namespace scat::adversarial
