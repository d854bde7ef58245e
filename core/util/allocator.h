// Process-wide malloc policy for tensor-heavy binaries.
//
// glibc's malloc serves every allocation above its mmap threshold (dynamic, at most 32 MiB)
// with a fresh mmap and gives it back with munmap on free, and it trims freed heap memory
// back to the kernel. A DepthNet forward allocates and frees the same large activations
// every pass, so each pass page-faults all of them in again (the kernel zeroes every page):
// on the 2-core machine a 640x192 batch-8 forward spent most of its time in the kernel
// (183 ms per frame against 51 with this policy; bench-depth-forward), and in a fresh
// process the first seconds of passes are several times slower until glibc raises its
// threshold. Worker threads make it worse: each gets its own arena of 64 MiB heaps.
//
// ConfigureAllocator keeps freed memory in the process for reuse instead:
//   - no mmap for ordinary allocations (M_MMAP_MAX 0),
//   - no trimming of freed heap memory back to the kernel (M_TRIM_THRESHOLD at its maximum),
//   - one arena for all threads (M_ARENA_MAX 1), so that memory freed by one thread serves
//     the next pass of another and no thread needs its own 64 MiB heaps.
// The cost: the resident size stays at the process's peak (it does not shrink after a large
// batch), which is what a server sized for its peak wants anyway.
//
// SCAT_MALLOC=system in the environment leaves glibc's defaults alone (and GLIBC_TUNABLES
// still applies either way).
//
// Thread-safety: call first thing in main(), before any other thread exists.
#pragma once

#include <string>

namespace scat {

// Applies the policy above unless SCAT_MALLOC=system. Returns a one-line description of what
// is in effect, for the start-up log.
std::string ConfigureAllocator();

}  // namespace scat
