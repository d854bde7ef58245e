#include "core/model/disp_to_depth.h"

namespace scat {

ScaledDisparity DispToDepth(const torch::Tensor& disp, double min_depth, double max_depth) {
  const double min_disp = 1.0 / max_depth;
  const double max_disp = 1.0 / min_depth;
  auto scaled = min_disp + (max_disp - min_disp) * disp;
  return {scaled, 1.0 / scaled};
}

}  // namespace scat
