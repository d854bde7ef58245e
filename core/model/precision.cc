#include "core/model/precision.h"

namespace scat {

bool CpuHasNativeBf16() {
#if defined(__GNUC__) && defined(__x86_64__)
  static const bool kHas = __builtin_cpu_supports("avx512bf16") || __builtin_cpu_supports("amx-bf16");
  return kHas;
#else
  return false;
#endif
}

StatusOr<Precision> ParsePrecision(const std::string& name) {
  if (name == "fp32") return Precision::kFloat32;
  if (name == "auto") return CpuHasNativeBf16() ? Precision::kBFloat16 : Precision::kFloat32;
  if (name == "bf16") {
    if (!CpuHasNativeBf16()) {
      return FailedPreconditionError(
          "precision bf16 needs a CPU with native bfloat16 (AVX-512 BF16 or AMX-BF16); this one has neither: use fp32 "
          "or auto");
    }
    return Precision::kBFloat16;
  }
  return InvalidArgumentError("precision must be fp32, bf16 or auto, got '" + name + "'");
}

std::string PrecisionName(Precision p) { return p == Precision::kBFloat16 ? "bf16" : "fp32"; }

}  // namespace scat
