// Conflict gradient surgery on θ-gradients held as one tensor per parameter (the parameter
// list's order). The vectors are the concatenation of the tensors; every sum runs in double.
//
// PCGrad (Yu et al. 2020, REFERENCE §1): when g·r < 0, g ← g − (g·r / ‖r‖²)·r, which removes
// the component of g that opposes r (afterwards g·r = 0); otherwise g is left alone.
//
// Thread-safety: pure functions over the tensors passed.
#pragma once

#include <torch/types.h>

#include <vector>

namespace scat::adversarial {

using GradientList = std::vector<torch::Tensor>;

double Dot(const GradientList& a, const GradientList& b);

// cos(a, b); 0 when either is the zero vector.
double Cosine(const GradientList& a, const GradientList& b);

struct SurgeryResult {
  double cosine = 0;       // cos(g, r) before any projection
  bool projected = false;  // g was changed
};

// Projects *g in place when it conflicts with r (see above).
SurgeryResult ProjectConflicting(GradientList* g, const GradientList& r);

}  // namespace scat::adversarial
