#include "trainer/adversarial/gradient_surgery.h"

#include <torch/torch.h>

#include <cmath>

namespace scat::adversarial {

double Dot(const GradientList& a, const GradientList& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    if (!a[i].defined() || !b[i].defined()) continue;
    // One fused pass per tensor (no double copies of ~27M gradients); the per-tensor sums add
    // up in double.
    sum += torch::dot(a[i].reshape(-1), b[i].reshape(-1)).item<double>();
  }
  return sum;
}

double Cosine(const GradientList& a, const GradientList& b) {
  const double na = Dot(a, a), nb = Dot(b, b);
  if (na <= 0 || nb <= 0) return 0;
  return Dot(a, b) / std::sqrt(na * nb);
}

SurgeryResult ProjectConflicting(GradientList* g, const GradientList& r) {
  SurgeryResult out;
  const double gr = Dot(*g, r), rr = Dot(r, r), gg = Dot(*g, *g);
  out.cosine = (gg > 0 && rr > 0) ? gr / std::sqrt(gg * rr) : 0;
  if (gr >= 0 || rr <= 0) return out;
  const double coefficient = gr / rr;
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < g->size() && i < r.size(); ++i) {
    if ((*g)[i].defined() && r[i].defined()) (*g)[i].sub_(r[i], coefficient);
  }
  out.projected = true;
  return out;
}

}  // namespace scat::adversarial
