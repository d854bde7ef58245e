#include "core/util/allocator.h"

#include <malloc.h>

#include <climits>
#include <cstdlib>
#include <cstring>

namespace scat {

std::string ConfigureAllocator() {
  const char* env = std::getenv("SCAT_MALLOC");
  if (env != nullptr && std::strcmp(env, "system") == 0) return "malloc=system (SCAT_MALLOC=system)";
  const bool ok = mallopt(M_MMAP_MAX, 0) == 1 && mallopt(M_TRIM_THRESHOLD, INT_MAX) == 1 &&
                  mallopt(M_ARENA_MAX, 1) == 1;
  return ok ? "malloc=retain (no mmap, no trim, one arena)" : "malloc=system (mallopt refused)";
}

}  // namespace scat
