// Sigmoid disparity to depth (Monodepth2, REFERENCE §2):
//   min_disp = 1/max_depth, max_disp = 1/min_depth,
//   scaled = min_disp + (max_disp − min_disp)·disp, depth = 1/scaled.
#pragma once

#include <torch/types.h>

namespace scat {

struct ScaledDisparity {
  torch::Tensor scaled_disp;
  torch::Tensor depth;
};

// Defaults: 0.1 m and 100 m.
ScaledDisparity DispToDepth(const torch::Tensor& disp, double min_depth = 0.1, double max_depth = 100.0);

}  // namespace scat
