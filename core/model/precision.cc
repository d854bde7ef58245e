#include "core/model/precision.h"

#include <cstdint>

#if defined(__x86_64__) && defined(__GNUC__)
#include <cpuid.h>
#endif

namespace scat {
namespace {

#if defined(__x86_64__) && defined(__GNUC__)
// From CPUID and XCR0 directly (GCC and Clang alike; Clang 14's __builtin_cpu_supports knows
// no "amx-bf16"): the instructions exist and the OS saves their register state.
bool DetectNativeBf16() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & (1u << 27))) return false;  // OSXSAVE: XGETBV usable
  uint32_t xcr0_lo = 0, xcr0_hi = 0;
  __asm__ volatile("xgetbv" : "=a"(xcr0_lo), "=d"(xcr0_hi) : "c"(0));
  const uint64_t xcr0 = (static_cast<uint64_t>(xcr0_hi) << 32) | xcr0_lo;
  const bool avx512_state = (xcr0 & 0xe6) == 0xe6;                         // XMM, YMM, opmask, ZMM
  const bool amx_state = (xcr0 & (3ull << 17)) == (3ull << 17);            // tile config and data
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return false;
  const unsigned max_subleaf = a;
  const bool amx_bf16 = (d >> 22) & 1u;                                     // CPUID.7.0:EDX[22]
  bool avx512_bf16 = false;
  if (max_subleaf >= 1 && __get_cpuid_count(7, 1, &a, &b, &c, &d)) avx512_bf16 = (a >> 5) & 1u;  // 7.1:EAX[5]
  return (avx512_bf16 && avx512_state) || (amx_bf16 && amx_state);
}
#else
bool DetectNativeBf16() { return false; }
#endif

}  // namespace

bool CpuHasNativeBf16() {
  static const bool kHas = DetectNativeBf16();
  return kHas;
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
