#include "core/util/allocator.h"

#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdlib>
#include <cstring>

namespace scat {
namespace {

// The test main() has already applied the policy (tests/test_main.cc); applying it again is
// harmless and returns the same description.
TEST(AllocatorTest, LargeBlocksComeFromTheHeapAndStayThereAfterFree) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // The sanitizers replace glibc's malloc, so mallopt has nothing to configure.
  ASSERT_EQ(ConfigureAllocator(), "malloc=system (mallopt refused)");
  GTEST_SKIP() << "glibc's malloc is replaced by the sanitizer's allocator in this build";
#endif
  ASSERT_EQ(ConfigureAllocator(), "malloc=retain (no mmap, no trim, one arena)");
  const size_t kBytes = size_t{96} << 20;  // above glibc's largest mmap threshold (32 MiB)
  const struct mallinfo2 before = mallinfo2();
  char* p = static_cast<char*>(std::malloc(kBytes));
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, kBytes);
  const struct mallinfo2 during = mallinfo2();
  EXPECT_EQ(during.hblkhd, before.hblkhd) << "a 96 MiB block was mmapped";
  EXPECT_GE(during.arena, before.arena + kBytes - (size_t{1} << 20));
  std::free(p);
  const struct mallinfo2 after = mallinfo2();
  EXPECT_GE(after.arena, during.arena) << "freed heap memory was trimmed back to the kernel";
  EXPECT_GE(after.fordblks, kBytes) << "the freed block is not kept for reuse";
  // The same size again reuses it: the heap does not grow.
  char* q = static_cast<char*>(std::malloc(kBytes));
  ASSERT_NE(q, nullptr);
  EXPECT_EQ(mallinfo2().arena, after.arena);
  std::free(q);
}

TEST(AllocatorTest, SystemPolicyOnRequest) {
  ASSERT_EQ(setenv("SCAT_MALLOC", "system", 1), 0);
  EXPECT_EQ(ConfigureAllocator(), "malloc=system (SCAT_MALLOC=system)");
  unsetenv("SCAT_MALLOC");
}

}  // namespace
}  // namespace scat
