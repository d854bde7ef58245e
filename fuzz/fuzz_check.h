// The fuzz targets' property check: a violated property aborts, which libFuzzer reports as a
// crash with the input and the replay tests (tests/fuzz/) as a failed test.
#pragma once

#include <cstdio>
#include <cstdlib>

namespace scat::fuzz {

inline void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz property violated: %s\n", what);
    std::abort();
  }
}

}  // namespace scat::fuzz
