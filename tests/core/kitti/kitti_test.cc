// core/kitti on the real KITTI clip in ../shared (skipped when absent) and on round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "core/io/file.h"
#include "core/io/image.h"
#include "core/kitti/calib.h"
#include "core/kitti/layout.h"
#include "core/kitti/poses.h"
#include "core/kitti/split.h"
#include "tests/test_util.h"

namespace scat::kitti {
namespace {
using scat::testing::TempDir;

const char kClip[] = "data/kitti_raw_clip";
std::string ClipRoot() { return scat::testing::SharedDir() + "/" + kClip; }
const char kClipDate[] = "2011_09_26";
const char kClipFolder[] = "2011_09_26/2011_09_26_drive_clip_sync";

TEST(KittiCalibTest, ReadsTheRealCamToCam) {
  SCAT_REQUIRE_SHARED(kClip);
  auto c = ReadCamToCam(CamToCamPath(ClipRoot(), kClipDate));
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->cameras.size(), 4u);
  const RectifiedCamera& c2 = c->cameras.at(2);
  EXPECT_DOUBLE_EQ(c2.P_rect[0], 7.215377e+02);
  EXPECT_DOUBLE_EQ(c2.P_rect[2], 6.095593e+02);
  EXPECT_DOUBLE_EQ(c2.P_rect[3], 4.485728e+01);
  EXPECT_DOUBLE_EQ(c2.P_rect[6], 1.728540e+02);
  EXPECT_DOUBLE_EQ(c2.P_rect[11], 2.745884e-03);
  EXPECT_EQ(c2.width, 1242);
  EXPECT_EQ(c2.height, 375);
  EXPECT_DOUBLE_EQ(c->cameras.at(0).R_rect[1], 9.837760e-03);
  EXPECT_EQ(c->calib_time, "09-Jan-2012 13:57:47");
  // Monodepth2's normalised K is this camera's, rounded.
  auto n = NormalizedIntrinsicsOf(c2);
  ASSERT_TRUE(n.ok());
  EXPECT_NEAR(n->fx, 0.58, 0.005);
  EXPECT_NEAR(n->fy, 1.92, 0.005);
}

TEST(KittiCalibTest, ReadsTheRealVeloToCamAndProjectsLidarIntoTheImage) {
  SCAT_REQUIRE_SHARED(kClip);
  auto c = ReadCamToCam(CamToCamPath(ClipRoot(), kClipDate));
  auto v = ReadVeloToCam(VeloToCamPath(ClipRoot(), kClipDate));
  ASSERT_TRUE(c.ok() && v.ok()) << v.status();
  EXPECT_DOUBLE_EQ(v->R[0], 7.533745e-03);
  EXPECT_DOUBLE_EQ(v->T[2], -2.717806e-01);
  auto P = VeloToImage(*c, *v, 2);
  ASSERT_TRUE(P.ok());
  auto bytes = ReadFile(VelodynePath(ClipRoot(), kClipFolder, 0));
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  const float* pts = reinterpret_cast<const float*>(bytes->data());
  const size_t n = bytes->size() / 16;
  ASSERT_GT(n, 1000u);
  size_t inside = 0;
  double min_depth = 1e9;
  for (size_t i = 0; i < n; ++i) {
    const float* p = pts + 4 * i;
    if (p[0] < 0) continue;  // behind the car (REFERENCE §3)
    double q[3];
    for (int r = 0; r < 3; ++r) q[r] = (*P)[r * 4] * p[0] + (*P)[r * 4 + 1] * p[1] + (*P)[r * 4 + 2] * p[2] + (*P)[r * 4 + 3];
    if (q[2] <= 0) continue;
    const double u = std::round(q[0] / q[2]) - 1, w = std::round(q[1] / q[2]) - 1;
    if (u >= 0 && w >= 0 && u < 1242 && w < 375) {
      ++inside;
      min_depth = std::min(min_depth, q[2]);
    }
  }
  // A KITTI scan puts ~15-20k points into the left image, none closer than the car's bonnet.
  EXPECT_GT(inside, 5000u);
  EXPECT_GT(min_depth, 1.0);
}

TEST(KittiCalibTest, RoundTripsThroughTheWriter) {
  CamToCamCalibration c;
  c.cameras[0] = PinholeCamera(371.2, 368.64, 320, 96, 640, 192);
  c.cameras[2] = PinholeCamera(371.2, 368.64, 320, 96, 640, 192);
  c.cameras[3] = PinholeCamera(371.2, 368.64, 320, 96, 640, 192, 0.54);
  TempDir dir;
  ASSERT_TRUE(WriteCamToCam(dir / "calib_cam_to_cam.txt", c).ok());
  auto back = ReadCamToCam(dir / "calib_cam_to_cam.txt");
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->cameras.size(), 3u);
  EXPECT_NEAR(back->cameras.at(3).P_rect[3], -371.2 * 0.54, 1e-4);
  EXPECT_EQ(back->cameras.at(2).width, 640);
  auto n = NormalizedIntrinsicsOf(back->cameras.at(2));
  EXPECT_NEAR(n->fx, 0.58, 1e-6);
  EXPECT_NEAR(n->fy, 1.92, 1e-6);
  EXPECT_NEAR(n->cy, 0.5, 1e-6);
  // The writer's text is what Monodepth2's read_calib_file expects: `key: floats`.
  auto e = ParseCalibEntries(FormatCamToCam(c));
  ASSERT_TRUE(e.ok());
  EXPECT_TRUE(CalibFloats(*e, "R_rect_00", 9).ok());
  EXPECT_TRUE(CalibFloats(*e, "K_02", 9).ok());

  VeloToCamCalibration v;
  v.R = {0, -1, 0, 0, 0, -1, 1, 0, 0};
  v.T = {0.1, -0.2, 0.3};
  ASSERT_TRUE(WriteVeloToCam(dir / "calib_velo_to_cam.txt", v).ok());
  auto vb = ReadVeloToCam(dir / "calib_velo_to_cam.txt");
  ASSERT_TRUE(vb.ok());
  EXPECT_EQ(vb->R, v.R);
  EXPECT_NEAR(vb->T[1], -0.2, 1e-12);
}

TEST(KittiCalibTest, MalformedFilesAreInvalidArgument) {
  EXPECT_EQ(ParseCamToCam("P_rect_02: 1 2 3\nS_rect_02: 10 10\n").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseCamToCam("no colon here\n").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseVeloToCam("R: 1 0 0 0 1 0 0 0 1\n").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ParseVeloToCam("R: 1 0 0 0 x 0 0 0 1\nT: 0 0 0\n").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ReadCamToCam("/nonexistent/calib.txt").status().code(), StatusCode::kNotFound);
}

TEST(KittiSplitTest, ParsesMonodepth2AndEigenLines) {
  auto s = ParseSplit("2011_09_26/2011_09_26_drive_0022_sync 473 r\n\n2011_09_26/2011_09_26_drive_0002_sync 0000000069 l\n");
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_EQ(s->size(), 2u);
  EXPECT_EQ((*s)[0], (SplitEntry{"2011_09_26/2011_09_26_drive_0022_sync", 473, 'r'}));
  EXPECT_EQ((*s)[1].frame, 69);
  EXPECT_EQ(DateOfFolder((*s)[1].folder), "2011_09_26");
  for (const char* bad : {"a/b 1 x\n", "a/b x l\n", "a/b 1\n", "nofolder 1 l\n", "a/b 1 l extra\n", "a/b -1 l\n"})
    EXPECT_EQ(ParseSplit(bad).status().code(), StatusCode::kInvalidArgument) << bad;
}

TEST(KittiSplitTest, RoundTripsThroughAFile) {
  std::vector<SplitEntry> e = {{DriveFolder("2000_01_01", 1), 5, 'l'}, {DriveFolder("2000_01_01", 12), 0, 'r'}};
  EXPECT_EQ(FormatSplit(e), "2000_01_01/2000_01_01_drive_0001_sync 5 l\n2000_01_01/2000_01_01_drive_0012_sync 0 r\n");
  TempDir dir;
  ASSERT_TRUE(WriteSplitFile(dir / "train_files.txt", e).ok());
  auto back = ReadSplitFile(dir / "train_files.txt");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, e);
}

TEST(KittiLayoutTest, PathsFollowTheRawLayout) {
  const std::string f = DriveFolder("2011_09_26", 22);
  EXPECT_EQ(f, "2011_09_26/2011_09_26_drive_0022_sync");
  EXPECT_EQ(ImagePath("R", f, 7), "R/2011_09_26/2011_09_26_drive_0022_sync/image_02/data/0000000007.png");
  EXPECT_EQ(ImagePath("R", f, 7, 'r'), "R/2011_09_26/2011_09_26_drive_0022_sync/image_03/data/0000000007.png");
  EXPECT_EQ(DepthGtPath("R", f, 12), "R/2011_09_26/2011_09_26_drive_0022_sync/proj_depth/groundtruth/image_02/0000000012.png");
  EXPECT_EQ(VelodynePath("R", f, 3), "R/2011_09_26/2011_09_26_drive_0022_sync/velodyne_points/data/0000000003.bin");
  EXPECT_EQ(CamToCamPath("R", "2011_09_26"), "R/2011_09_26/calib_cam_to_cam.txt");
  EXPECT_EQ(PosesPath("R", f), "R/2011_09_26/2011_09_26_drive_0022_sync/poses.txt");
}

TEST(KittiLayoutTest, ListsAndReadsTheRealClip) {
  SCAT_REQUIRE_SHARED(kClip);
  auto frames = ListFrames(ClipRoot(), kClipFolder);
  ASSERT_TRUE(frames.ok()) << frames.status();
  ASSERT_EQ(frames->size(), 20u);
  EXPECT_EQ(frames->front(), 0);
  EXPECT_EQ(frames->back(), 19);
  auto img = ReadImage(ImagePath(ClipRoot(), kClipFolder, 3));
  ASSERT_TRUE(img.ok()) << img.status();
  auto c = ReadCamToCam(CamToCamPath(ClipRoot(), DateOfFolder(kClipFolder)));
  ASSERT_TRUE(c.ok());
  // The image is the rectified size the calibration states (KITTI raw, 2011_09_26).
  EXPECT_NEAR(img->cols, c->cameras.at(2).width, 2);
  EXPECT_NEAR(img->rows, c->cameras.at(2).height, 2);
  EXPECT_EQ(ListFrames(ClipRoot(), kClipFolder, 'r').status().code(), StatusCode::kNotFound);
}

TEST(KittiPosesTest, RoundTripAndRigidAlgebra) {
  const double c = std::cos(0.3), s = std::sin(0.3);
  Mat34 a = {c, 0, s, 1.5, 0, 1, 0, -0.2, -s, 0, c, 7.0};
  Mat34 id = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  Mat34 prod = Compose(a, InverseRigid(a));
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(prod[i], id[i], 1e-12);
  TempDir dir;
  ASSERT_TRUE(WritePoses(dir / "poses.txt", {id, a}).ok());
  auto back = ReadPoses(dir / "poses.txt");
  ASSERT_TRUE(back.ok());
  ASSERT_EQ(back->size(), 2u);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR((*back)[1][i], a[i], 1e-8);
  EXPECT_EQ(ParsePoses("1 2 3\n").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParsePoses("1 0 0 0 0 1 0 0 0 0 1 0 x\n").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace scat::kitti
