// The main() of every test binary: the binaries' own malloc policy (core/util/allocator.h),
// so that tests run tensors the way the tools do, then GoogleTest.
#include <gtest/gtest.h>

#include "core/util/allocator.h"

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
