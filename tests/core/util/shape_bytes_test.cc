// ShapeBytes: the checked byte size of an untrusted shape (the .ckpt and .npy readers).
#include "core/util/shape_bytes.h"

#include <gtest/gtest.h>

namespace scat {
namespace {

TEST(ShapeBytesTest, ProductTimesElementSizeOrNothing) {
  EXPECT_EQ(ShapeBytes({2, 3, 4}, 4), 96u);
  EXPECT_EQ(ShapeBytes({}, 8), 8u);          // a scalar
  EXPECT_EQ(ShapeBytes({5, 0, 7}, 4), 0u);   // empty
  EXPECT_EQ(ShapeBytes({-1, 4}, 4), std::nullopt);
  EXPECT_EQ(ShapeBytes({int64_t{1} << 32, int64_t{1} << 32}, 4), std::nullopt);  // 2^64 elements wrap to 0
  EXPECT_EQ(ShapeBytes({int64_t{1} << 61}, 8), std::nullopt);                    // 2^64 bytes wrap to 0
  EXPECT_EQ(ShapeBytes({int64_t{1} << 61}, 4), uint64_t{1} << 63);
}

}  // namespace
}  // namespace scat
