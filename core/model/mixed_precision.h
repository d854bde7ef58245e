// Mixed precision for training: inside a MixedPrecisionScope with Precision::kBFloat16,
// LibTorch's autocast runs convolutions and matrix products in bfloat16 (weights stay
// float32, their bfloat16 copies are made once per scope; batch norm, activations and
// the optimiser see what autocast gives them). With Precision::kFloat32 the scope does
// nothing. The trainer opens one around each network forward only: the losses, the
// geometry and the optimiser stay in float32 (callers cast the networks' outputs back).
//
// Where bfloat16 pays: CPUs with native bfloat16 arithmetic (precision.h detects it; the
// trainer refuses bf16 elsewhere) and CUDA devices.
//
// Thread-safety: autocast state is per thread; a scope must end on the thread that opened
// it (RAII, not copyable).
#pragma once

#include <torch/types.h>

#include "core/model/precision.h"

namespace scat {

class MixedPrecisionScope {
 public:
  MixedPrecisionScope(Precision precision, torch::Device device);
  ~MixedPrecisionScope();
  MixedPrecisionScope(const MixedPrecisionScope&) = delete;
  MixedPrecisionScope& operator=(const MixedPrecisionScope&) = delete;

 private:
  bool active_ = false;
  bool cuda_ = false;
  bool was_enabled_ = false;
  c10::ScalarType was_dtype_ = c10::ScalarType::Float;
};

}  // namespace scat
