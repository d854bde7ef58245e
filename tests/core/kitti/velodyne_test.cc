// core/kitti/velodyne: scan reading and Monodepth2's LiDAR projection, on hand-made points
// and on frame 0 of the real KITTI clip in ../shared (skipped when absent).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cstring>

#include "core/io/file.h"
#include "core/kitti/calib.h"
#include "core/kitti/layout.h"
#include "core/kitti/velodyne.h"
#include "tests/test_util.h"

namespace scat::kitti {
namespace {
using scat::testing::TempDir;

const char kClip[] = "data/kitti_raw_clip";
std::string ClipRoot() { return scat::testing::SharedDir() + "/" + kClip; }
const char kClipFolder[] = "2011_09_26/2011_09_26_drive_clip_sync";

// Velodyne -> image for a pinhole camera f = 100, c = (50, 25), Velodyne axes (x forward,
// y left, z up) turned into camera axes (x right, y down, z forward): cam = (-y, -z, x), so
// u = 50 - 100 y / x - 1 and v = 25 - 100 z / x - 1 after Monodepth2's rounding.
Mat34 SimpleP() {
  return {50, -100, 0, 0,  //
          25, 0, -100, 0,  //
          1, 0, 0, 0};
}

std::string Bytes(const std::vector<VelodynePoint>& pts) {
  std::string s(pts.size() * 16, '\0');
  std::memcpy(s.data(), pts.data(), s.size());
  return s;
}

TEST(VelodyneTest, ParsesPointsAndRefusesATruncatedScan) {
  std::vector<VelodynePoint> pts = {{1, 2, 3, 0.5f}, {-4, 5.5f, 6, 0}};
  auto back = ParseVelodyneScan(Bytes(pts));
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->size(), 2u);
  EXPECT_EQ((*back)[1].x, -4.f);
  EXPECT_EQ((*back)[1].y, 5.5f);
  EXPECT_EQ((*back)[0].reflectance, 0.5f);
  auto bad = ParseVelodyneScan(Bytes(pts).substr(0, 30));
  EXPECT_EQ(bad.status().code(), StatusCode::kDataLoss);
  EXPECT_TRUE(ParseVelodyneScan("")->empty());
}

TEST(VelodyneTest, ReadScanNamesTheMissingOrTruncatedFile) {
  TempDir dir;
  auto missing = ReadVelodyneScan(dir / "nope.bin");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("nope.bin"), std::string::npos);
  ASSERT_TRUE(WriteFileAtomic(dir / "short.bin", std::string(20, '\0')).ok());
  auto truncated = ReadVelodyneScan(dir / "short.bin");
  EXPECT_EQ(truncated.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(truncated.status().message().find("short.bin"), std::string::npos);
}

TEST(VelodyneTest, ProjectsNearestWinsAndDropsPointsBehindOrOutside) {
  std::vector<VelodynePoint> pts = {
      {10, 0, 0, 0},       // (49, 24) at 10 m
      {20, 0, 0, 0},       // same pixel, farther: loses
      {4, 0, 0, 0},        // same pixel, nearer: wins -> 4 m
      {5, -0.5f, 0.25f, 0},  // cam (0.5, -0.25, 5): u = 50 + 10 - 1 = 59, v = 25 - 5 - 1 = 19
      {-10, 0, 0, 0},      // behind: dropped (it would hit (49, 24) with z = -10 and zero it)
      {10, 20, 0, 0},      // cam x = -20 -> u = 50 - 200 - 1 < 0: outside
      {10, 0, -10, 0},     // cam y = 10 -> v = 25 + 100 - 1 >= 50: outside
      {1, 0.5f, 0, 0},     // u = 50 - 50 - 1 = -1: outside by the -1
      {1, -0.49f, 0, 0},   // u = 50 + 49 - 1 = 98: inside, last column but one
  };
  auto d = ProjectVelodyne(pts, SimpleP(), 100, 50);
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->type(), CV_32F);
  ASSERT_EQ(d->size(), cv::Size(100, 50));
  EXPECT_FLOAT_EQ(d->at<float>(24, 49), 4.f);
  EXPECT_FLOAT_EQ(d->at<float>(19, 59), 5.f);
  EXPECT_FLOAT_EQ(d->at<float>(24, 98), 1.f);
  EXPECT_EQ(cv::countNonZero(*d), 3);
}

TEST(VelodyneTest, RoundsHalfToEvenAsNumPy) {
  // u = round(y / x) - 1, v = round(z / x) - 1, depth x.
  const Mat34 P = {0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0};
  std::vector<VelodynePoint> pts = {
      {1, 2.5f, 1.5f, 0},  // round(2.5) = 2, round(1.5) = 2 -> (u, v) = (1, 1)
      {1, 3.5f, 2.5f, 0},  // 4, 2 -> (3, 1)
      {2, 5, 3, 0},        // 2.5, 1.5 again -> (1, 1), farther: loses
  };
  auto d = ProjectVelodyne(pts, P, 8, 4);
  ASSERT_TRUE(d.ok());
  EXPECT_FLOAT_EQ(d->at<float>(1, 1), 1.f);
  EXPECT_FLOAT_EQ(d->at<float>(1, 3), 1.f);
  EXPECT_EQ(cv::countNonZero(*d), 2);  // half away from zero would have used (2, 2) and (4, 2)
}

TEST(VelodyneTest, RefusesAnEmptySize) {
  EXPECT_EQ(ProjectVelodyne({}, SimpleP(), 0, 10).status().code(), StatusCode::kInvalidArgument);
}

TEST(VelodyneTest, RealClipFrameZeroGivesTheExpectedSparseDepth) {
  SCAT_REQUIRE_SHARED(kClip);
  auto d = VelodyneDepthGt(ClipRoot(), kClipFolder, 0, 'l');
  ASSERT_TRUE(d.ok()) << d.status();
  ASSERT_EQ(d->size(), cv::Size(1242, 375));
  const int n = cv::countNonZero(*d);
  double lo = 0, hi = 0;
  cv::minMaxLoc(*d, nullptr, &hi);
  cv::Mat mask = *d > 0;
  cv::minMaxLoc(*d, &lo, nullptr, nullptr, nullptr, mask);
  // The numbers of an independent pure-Python port of Monodepth2's generate_depth_map on the
  // same files (16340 pixels, 3.04957 .. 78.09695 m, sum 192487.78 m).
  EXPECT_EQ(n, 16340);
  EXPECT_NEAR(lo, 3.04957, 1e-4);
  EXPECT_NEAR(hi, 78.09695, 1e-4);
  EXPECT_NEAR(cv::sum(*d)[0], 192487.78, 0.5);
}

TEST(VelodyneTest, MissingScanOrCalibrationIsNotFound) {
  SCAT_REQUIRE_SHARED(kClip);
  auto d = VelodyneDepthGt(ClipRoot(), kClipFolder, 999999, 'l');
  EXPECT_EQ(d.status().code(), StatusCode::kNotFound);
  EXPECT_NE(d.status().message().find("0000999999.bin"), std::string::npos) << d.status();
  TempDir dir;
  EXPECT_EQ(VelodyneDepthGt(dir.path(), "2011_09_26/x_sync", 0, 'l').status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace scat::kitti
