// Run-time choice between an AVX2 build and a baseline build of the same loop body, for the
// hand-written CPU kernels (GCC 12 does not vectorise `target_clones` functions, so the
// kernels inline one body into a SCAT_AVX2 function and a plain one, and pick with
// CpuHasAvx2()). On other compilers or CPUs both names are the baseline build.
#pragma once

#define SCAT_ALWAYS_INLINE inline __attribute__((always_inline))

#if defined(__GNUC__) && defined(__x86_64__)
#define SCAT_AVX2 __attribute__((target("avx2")))
namespace scat {
inline bool CpuHasAvx2() {
  static const bool kHas = __builtin_cpu_supports("avx2");
  return kHas;
}
}  // namespace scat
#else
#define SCAT_AVX2
namespace scat {
inline bool CpuHasAvx2() { return false; }
}  // namespace scat
#endif
