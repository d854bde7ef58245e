// LibTorch's intra-op thread count.
//
// LibTorch sizes its OpenMP pool from omp_get_max_threads(), which on this Debian build
// (libgomp + OpenBLAS-openmp) reports 1 unless OMP_NUM_THREADS is set: left alone, every
// network would run on one core. Every binary therefore calls ConfigureTorchThreads once at
// start-up, before any parallel work.
//
// Thread-safety: call from main() before other threads use LibTorch.
#pragma once

namespace scat {

// `requested` > 0: that many; 0: OMP_NUM_THREADS when set, else every hardware thread.
// Returns the count now in effect.
int ConfigureTorchThreads(int requested = 0);

}  // namespace scat
