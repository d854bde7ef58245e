// data.aux_root: mode supervised with an auxiliary real-video folder. Real scat-train processes
// on a tiny TinyCity; the video is that TinyCity's own left frames in two drive subfolders. Every
// step logs the auxiliary Monodepth2 loss and trains the pose network it needs (the checkpoint
// holds one); a resumed run logs the same auxiliary losses as an uninterrupted one (the
// auxiliary batch of step s depends on s alone); a folder too small for one batch, and the
// option outside mode supervised, are refused with the reason.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/checkpoint/checkpoint.h"
#include "core/io/file.h"
#include "tests/test_util.h"
#include "trainer/train/progress.h"

namespace scat::train {
namespace {
namespace fs = std::filesystem;

std::string Bin(const std::string& name) { return testing::BinDir() + "/" + name; }

class AuxVideoTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    auto r = testing::Exec(Bin("scat-synth") + " --output " + (*dir_ / "data") +
                           " --sequences 1 --frames 8 --width 64 --height 64 --seed 4 --test-fraction 0 --val-fraction 0 --no-stereo");
    ASSERT_EQ(r.code, 0) << r.output;
    const fs::path frames = fs::path(*dir_ / "data") / "2000_01_01/2000_01_01_drive_0001_sync/image_02/data";
    for (int d = 0; d < 2; ++d) {  // two drives of 4 frames: 2 samples each
      const fs::path drive = fs::path(*dir_ / "video") / ("drive" + std::to_string(d));
      fs::create_directories(drive);
      for (int i = 0; i < 4; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "%010d.png", d * 4 + i);
        fs::create_symlink(frames / name, drive / name);
      }
      ASSERT_TRUE(WriteFileAtomic((drive / "intrinsics.txt").string(), "37.12 37.12 32 32 64 64\n").ok());
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Args(const std::string& out, int steps) {
    return " --data " + (*dir_ / "data") + " --output " + out + " --set data.aux_root=" + (*dir_ / "video") +
           " --set train.mode=supervised --set model.width=64 --set model.height=64 --set train.batch_size=2" +
           " --set train.max_steps=" + std::to_string(steps) + " --set train.threads=1 --set train.num_workers=1" +
           " --set output.log_every_steps=1 --set data.val_split=none --set model.pose_translation_gain=100";
  }
  static std::vector<double> AuxLosses(const std::string& run) {
    auto log = ReadJsonl(run + "/log.jsonl");
    EXPECT_TRUE(log.ok()) << log.status();
    std::vector<double> out;
    if (!log.ok()) return out;
    for (const auto& r : *log) {
      if (r.contains("aux_loss")) out.push_back(r["aux_loss"].get<double>());
    }
    return out;
  }
  static testing::TempDir* dir_;
};
testing::TempDir* AuxVideoTest::dir_ = nullptr;

TEST_F(AuxVideoTest, EveryStepAddsTheVideoTermAndResumesExactly) {
  const std::string full = *dir_ / "full", part = *dir_ / "part";
  auto a = testing::Exec(Bin("scat-train") + Args(full, 5));
  ASSERT_EQ(a.code, 0) << a.output;
  EXPECT_NE(a.output.find("auxiliary video"), std::string::npos) << a.output;
  const auto losses = AuxLosses(full);
  ASSERT_EQ(losses.size(), 5u);
  for (double l : losses) {
    EXPECT_GT(l, 0.0);
    EXPECT_LT(l, 1.0);
  }
  auto meta = ReadCheckpointMetadata(full + "/last.ckpt");
  ASSERT_TRUE(meta.ok()) << meta.status();
  EXPECT_TRUE(meta->has_pose) << "the auxiliary term needs a pose network, and the checkpoint keeps it";

  // 3 steps, then resumed to 5: the auxiliary batches (and so their losses) are the same.
  auto b = testing::Exec(Bin("scat-train") + Args(part, 3));
  ASSERT_EQ(b.code, 0) << b.output;
  auto c = testing::Exec(Bin("scat-train") + " --resume --output " + part + " --set train.max_steps=5");
  ASSERT_EQ(c.code, 0) << c.output;
  const auto resumed = AuxLosses(part);
  ASSERT_EQ(resumed.size(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_NEAR(resumed[i], losses[i], 1e-4 * losses[i]) << "step " << i + 1;
}

TEST_F(AuxVideoTest, TooFewFramesAndOtherModesAreRefused) {
  auto small = testing::Exec(Bin("scat-train") + Args(*dir_ / "small", 2) + " --set train.batch_size=5");
  EXPECT_NE(small.code, 0);
  EXPECT_NE(small.output.find("fewer than one batch"), std::string::npos) << small.output;
  auto baseline = testing::Exec(Bin("scat-train") + Args(*dir_ / "baseline", 2) + " --set train.mode=baseline");
  EXPECT_NE(baseline.code, 0);
  EXPECT_NE(baseline.output.find("data.aux_root is for mode supervised"), std::string::npos) << baseline.output;
}

}  // namespace
}  // namespace scat::train
