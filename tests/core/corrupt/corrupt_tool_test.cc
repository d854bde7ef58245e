// End-to-end tests of the scat-corrupt binary (skipped when it is not built) and of the
// Lanczos input preparation against the reference's clean frame.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <filesystem>

#include "core/corrupt/corruption.h"
#include "core/io/image.h"
#include "tests/core/corrupt/read_rgb.h"
#include "tests/test_util.h"

namespace scat::corrupt {
namespace {
namespace fs = std::filesystem;

const char* kFrame = "data/kitti_raw_clip/2011_09_26/2011_09_26_drive_clip_sync/image_02/data/0000000000.png";

using ::scat::testing::ReadRgb;

TEST(LanczosTest, ResizingTheRawFrameGivesTheReferenceCleanFrame) {
  SCAT_REQUIRE_SHARED(kFrame);
  SCAT_REQUIRE_SHARED("data/kittic_reference/clean.png");
  const cv::Mat raw = ReadRgb(testing::SharedDir() + "/" + kFrame);
  auto r = ResizeLanczos(raw, 640, 192);
  ASSERT_TRUE(r.ok()) << r.status();
  const cv::Mat clean = ReadRgb(testing::SharedDir() + "/data/kittic_reference/clean.png");
  EXPECT_EQ(cv::norm(*r, clean, cv::NORM_INF), 0) << "Pillow LANCZOS re-implementation differs";
}

int RunTool(const std::string& args) {
  const std::string cmd = testing::BinDir() + "/scat-corrupt " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(CorruptToolTest, WritesTheKittiCLayoutAndResumes) {
  SCAT_REQUIRE_SHARED(kFrame);
  SCAT_REQUIRE_SHARED("data/kittic_reference/clean.png");
  if (!fs::exists(testing::BinDir() + "/scat-corrupt")) GTEST_SKIP() << "scat-corrupt is not built";
  testing::TempDir dir;
  // A small KITTI-like tree: <date>/<drive>/image_02/data/<frame>.png
  const fs::path rel = "2011_09_26/drive_0001_sync/image_02/data/0000000000.png";
  fs::create_directories((fs::path(dir.path()) / "in" / rel).parent_path());
  fs::copy_file(testing::SharedDir() + "/" + kFrame, fs::path(dir.path()) / "in" / rel);
  const std::string args = "--input " + dir / "in" + " --output " + dir / "out" +
                           " --corruption brightness,fog --severity 1,3 --seed 42 --threads 2";
  ASSERT_EQ(RunTool(args), 0);
  for (const std::string c : {"brightness", "fog"})
    for (const std::string s : {"1", "3"}) {
      const fs::path out = fs::path(dir.path()) / "out" / c / s / rel;
      ASSERT_TRUE(fs::exists(out)) << out;
      // Lanczos resize + corruption on the raw frame give the reference's pixels.
      const cv::Mat got = ReadRgb(out.string());
      const cv::Mat ref = ReadRgb(testing::SharedDir() + "/data/kittic_reference/" + c + "/" + s + ".png");
      EXPECT_EQ(cv::norm(got, ref, cv::NORM_INF), 0) << c << "/" << s;
    }
  EXPECT_FALSE(fs::exists(fs::path(dir.path()) / "out" / "fog" / "2"));
  // Resume: a finished file is left alone (its mtime does not change), a missing one is redone.
  const fs::path kept = fs::path(dir.path()) / "out" / "fog" / "3" / rel;
  const fs::path gone = fs::path(dir.path()) / "out" / "fog" / "1" / rel;
  const auto before = fs::last_write_time(kept);
  fs::remove(gone);
  ASSERT_EQ(RunTool(args), 0);
  EXPECT_EQ(fs::last_write_time(kept), before);
  EXPECT_TRUE(fs::exists(gone));
  // No temporary files left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir / "out")) {
    if (e.is_regular_file()) {
      EXPECT_EQ(e.path().extension(), ".png") << e.path();
    }
  }
}

TEST(CorruptToolTest, BadArgumentsExitWithTwo) {
  if (!fs::exists(testing::BinDir() + "/scat-corrupt")) GTEST_SKIP() << "scat-corrupt is not built";
  testing::TempDir dir;
  EXPECT_EQ(RunTool("--input /nonexistent.png --output " + dir / "o"), 2);
  EXPECT_EQ(RunTool("--input x.png --output " + dir / "o" + " --corruption rain"), 2);
  EXPECT_EQ(RunTool("--input x.png --output " + dir / "o" + " --severity 6"), 2);
  EXPECT_EQ(RunTool("--list"), 0);
}

}  // namespace
}  // namespace scat::corrupt
