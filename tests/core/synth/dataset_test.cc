// The dataset scat-synth writes: KITTI raw layout readable by core/kitti, depth PNGs, poses,
// disjoint splits, byte-identical output for the same seed, and the binary end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "core/io/depth_png.h"
#include "core/io/file.h"
#include "core/io/image.h"
#include "core/kitti/calib.h"
#include "core/kitti/layout.h"
#include "core/kitti/poses.h"
#include "core/kitti/split.h"
#include "core/synth/dataset_writer.h"
#include "tests/test_util.h"

namespace scat::synth {
namespace {
namespace fs = std::filesystem;
using scat::testing::TempDir;

TinyCityOptions Tiny(const std::string& out, int threads) {
  TinyCityOptions o;
  o.output = out;
  o.sequences = 3;
  o.frames = 4;
  o.seed = 7;
  o.threads = threads;
  o.scene.width = 64;
  o.scene.height = 32;
  o.scene.lookahead_m = 80;
  return o;
}

std::map<std::string, std::string> AllFiles(const std::string& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = *ReadFile(e.path().string());
  return out;
}

TEST(DatasetTest, LayoutCalibrationDepthPosesAndSplitsReadBack) {
  TempDir dir;
  auto sum = WriteTinyCity(Tiny(dir.path(), 2));
  ASSERT_TRUE(sum.ok()) << sum.status();
  ASSERT_EQ(sum->folders.size(), 3u);
  EXPECT_EQ(sum->folders[0], "2000_01_01/2000_01_01_drive_0001_sync");

  auto cam = kitti::ReadCamToCam(kitti::CamToCamPath(dir.path(), "2000_01_01"));
  ASSERT_TRUE(cam.ok()) << cam.status();
  auto n = kitti::NormalizedIntrinsicsOf(cam->cameras.at(2));
  ASSERT_TRUE(n.ok());
  EXPECT_NEAR(n->fx, 0.58, 1e-6);
  EXPECT_NEAR(n->fy, 1.92, 1e-6);
  EXPECT_NEAR(n->cx, 0.5, 1e-6);
  EXPECT_TRUE(kitti::ReadVeloToCam(kitti::VeloToCamPath(dir.path(), "2000_01_01")).ok());
  // The right camera: same intrinsics, KITTI's -fx·baseline term in P_rect_03.
  const auto& p2 = cam->cameras.at(2).P_rect;
  const auto& p3 = cam->cameras.at(3).P_rect;
  for (int i : {0, 2, 5, 6}) EXPECT_DOUBLE_EQ(p3[i], p2[i]);
  EXPECT_DOUBLE_EQ(p2[3], 0.0);
  EXPECT_NEAR(p3[3], -p2[0] * 0.54, 1e-6 * p2[0]);
  auto n3 = kitti::NormalizedIntrinsicsOf(cam->cameras.at(3));
  ASSERT_TRUE(n3.ok());
  EXPECT_NEAR(n3->fx, 0.58, 1e-6);

  auto train = kitti::ReadSplitFile(dir / "splits/train_files.txt");
  auto val = kitti::ReadSplitFile(dir / "splits/val_files.txt");
  auto test = kitti::ReadSplitFile(dir / "splits/test_files.txt");
  ASSERT_TRUE(train.ok() && val.ok() && test.ok());
  EXPECT_EQ(*train, sum->train);
  // 3 drives: 2 train (frames 1..2 with both neighbours; every 10th would be val but 4
  // frames have none -> no val drive is possible with 2 left), 1 test drive with all frames.
  EXPECT_EQ(train->size(), 4u);
  EXPECT_EQ(test->size(), 4u);
  for (const auto& t : *test)
    for (const auto& r : *train) ASSERT_NE(t.folder, r.folder) << "test drives must not be trained on";
  for (const auto* split : {&*train, &*val, &*test})
    for (const auto& e : *split) {
      auto img = ReadImage(kitti::ImagePath(dir.path(), e.folder, e.frame, e.side));
      ASSERT_TRUE(img.ok()) << img.status();
      EXPECT_EQ(img->cols, 64);
      EXPECT_EQ(img->rows, 32);
      auto depth = ReadDepthPng(kitti::DepthGtPath(dir.path(), e.folder, e.frame, e.side));
      ASSERT_TRUE(depth.ok()) << depth.status();
      double mx;
      cv::minMaxLoc(*depth, nullptr, &mx);
      EXPECT_GT(mx, 1.0);
      EXPECT_LT(mx, 250.5);
    }
  for (const auto& folder : sum->folders) {
    for (char side : {'l', 'r'}) {
      auto frames = kitti::ListFrames(dir.path(), folder, side);
      ASSERT_TRUE(frames.ok()) << side;
      EXPECT_EQ(*frames, (std::vector<int>{0, 1, 2, 3})) << side;
    }
    // image_03 is a different view of the same street, with its own depth.
    auto l = ReadImage(kitti::ImagePath(dir.path(), folder, 1, 'l'));
    auto r = ReadImage(kitti::ImagePath(dir.path(), folder, 1, 'r'));
    auto dr = ReadDepthPng(kitti::DepthGtPath(dir.path(), folder, 1, 'r'));
    ASSERT_TRUE(l.ok() && r.ok() && dr.ok());
    EXPECT_GT(cv::norm(*l, *r, cv::NORM_L1) / l->total(), 1.0);
    double mx;
    cv::minMaxLoc(*dr, nullptr, &mx);
    EXPECT_GT(mx, 1.0);
    EXPECT_TRUE(fs::exists(dir / (folder + "/image_03/timestamps.txt")));
    auto poses = kitti::ReadPoses(kitti::PosesPath(dir.path(), folder));
    ASSERT_TRUE(poses.ok()) << poses.status();
    ASSERT_EQ(poses->size(), 4u);
    const kitti::Mat34 id = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    for (int i = 0; i < 12; ++i) EXPECT_NEAR((*poses)[0][i], id[i], 1e-9);
    for (size_t f = 1; f < poses->size(); ++f) {
      const auto rel = kitti::Compose(kitti::InverseRigid((*poses)[f - 1]), (*poses)[f]);
      const double step = std::sqrt(rel[3] * rel[3] + rel[7] * rel[7] + rel[11] * rel[11]);
      EXPECT_GE(step, 0.3 - 1e-4);
      EXPECT_LE(step, 1.5 + 1e-3);
      EXPECT_GT(rel[11], 0.95 * step) << "the camera drives forward (+z)";
      EXPECT_NEAR(rel[7], 0.0, 1e-6) << "a flat road: no vertical motion";
    }
  }
}

TEST(DatasetTest, SameSeedGivesByteIdenticalFilesWhateverTheThreads) {
  TempDir a, b, c;
  ASSERT_TRUE(WriteTinyCity(Tiny(a.path(), 1)).ok());
  ASSERT_TRUE(WriteTinyCity(Tiny(b.path(), 2)).ok());
  TinyCityOptions other = Tiny(c.path(), 2);
  other.seed = 8;
  ASSERT_TRUE(WriteTinyCity(other).ok());
  const auto fa = AllFiles(a.path()), fb = AllFiles(b.path()), fc = AllFiles(c.path());
  // Per drive: 4 frames x (image, depth) x 2 cameras, poses, scene.json, 2 timestamps.
  EXPECT_EQ(fa.size(), 3u * (4 * 2 * 2 + 4) + 2 + 3);
  EXPECT_TRUE(fa == fb);
  const std::string img = kitti::ImagePath("", kitti::DriveFolder("2000_01_01", 1), 2).substr(1);
  ASSERT_TRUE(fa.count(img) && fc.count(img));
  EXPECT_NE(fa.at(img), fc.at(img));
}

TEST(DatasetTest, SplitsHoldOutWholeDrives) {
  TinyCityOptions o;
  o.frames = 20;
  std::vector<std::string> folders;
  for (int i = 1; i <= 10; ++i) folders.push_back(kitti::DriveFolder("d", i));
  TinyCitySummary s;
  MakeSplits(o, folders, &s);
  EXPECT_EQ(s.train.size(), 7u * 18);
  EXPECT_EQ(s.val.size(), 1u * 18);
  EXPECT_EQ(s.test.size(), 2u * 20);
  EXPECT_EQ(s.test.front().folder, folders[8]);
  TinyCitySummary one;
  MakeSplits(o, {folders[0]}, &one);
  EXPECT_TRUE(one.test.empty());
  EXPECT_EQ(one.val.size(), 2u);  // frames 5 and 15
  EXPECT_EQ(one.train.size(), 16u);
}

TEST(DatasetTest, MonoOnlyAndBothSidesInSplits) {
  TempDir mono, both;
  TinyCityOptions o = Tiny(mono.path(), 2);
  o.stereo = false;
  auto sum = WriteTinyCity(o);
  ASSERT_TRUE(sum.ok()) << sum.status();
  EXPECT_EQ(sum->images_written, 3 * 4);
  EXPECT_FALSE(fs::exists(mono / (sum->folders[0] + "/image_03")));
  o.split_sides = "lr";
  EXPECT_EQ(WriteTinyCity(o).status().code(), StatusCode::kInvalidArgument) << "lr needs the right camera";
  o = Tiny(both.path(), 2);
  o.split_sides = "lr";
  sum = WriteTinyCity(o);
  ASSERT_TRUE(sum.ok()) << sum.status();
  EXPECT_EQ(sum->images_written, 2 * 3 * 4);
  ASSERT_EQ(sum->train.size(), 8u);  // frames 1, 2 of two training drives, l and r
  EXPECT_EQ(sum->train[0].side, 'l');
  EXPECT_EQ(sum->train[1].side, 'r');
  EXPECT_EQ(sum->train[1].frame, sum->train[0].frame);
  for (const auto& e : sum->test) EXPECT_EQ(e.side, 'l');
  for (const auto& e : sum->train) EXPECT_TRUE(fs::exists(kitti::ImagePath(both.path(), e.folder, e.frame, e.side)));
}

TEST(DatasetTest, ScatSynthBinaryWritesADataset) {
  const std::string bin = scat::testing::BinDir() + "/scat-synth";
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  TempDir dir;
  const std::string cmd = bin + " --output " + dir.path() + " --sequences 2 --frames 3 --width 48 --height 24 --seed 5 > " +
                          dir.path() + "/log.txt 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << *ReadFile(dir / "log.txt");
  EXPECT_TRUE(fs::exists(kitti::ImagePath(dir.path(), kitti::DriveFolder("2000_01_01", 2), 2)));
  auto test = kitti::ReadSplitFile(dir / "splits/test_files.txt");
  ASSERT_TRUE(test.ok());
  EXPECT_EQ(test->size(), 3u);
  EXPECT_TRUE(fs::exists(kitti::ImagePath(dir.path(), kitti::DriveFolder("2000_01_01", 2), 2, 'r')));
  const std::string bad = bin + " --output " + dir.path() + "/x --frames 2 > /dev/null 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  TempDir mono;
  const std::string no_stereo = bin + " --output " + mono.path() + " --sequences 1 --frames 3 --width 48 --height 24 --no-stereo > " +
                                mono.path() + "/log.txt 2>&1";
  ASSERT_EQ(std::system(no_stereo.c_str()), 0) << *ReadFile(mono / "log.txt");
  EXPECT_TRUE(fs::exists(kitti::ImagePath(mono.path(), kitti::DriveFolder("2000_01_01", 1), 2, 'l')));
  EXPECT_FALSE(fs::exists(kitti::ImagePath(mono.path(), kitti::DriveFolder("2000_01_01", 1), 2, 'r')));
}

}  // namespace
}  // namespace scat::synth
