// Clocks the benchmarks share: wall time, and the CPU time this process used (all threads),
// which does not count the time other jobs hold the shared cores.
#pragma once

#include <sys/resource.h>

#include <chrono>

namespace scat::bench {

using Clock = std::chrono::steady_clock;

inline double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

inline double CpuSeconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Minor page faults of this process so far (first touches of fresh memory: each costs a trap).
inline long MinorFaults() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

}  // namespace scat::bench
