// End-to-end tests of the real binaries: scat-init-model, scat-predict, scat-inspect,
// scat-import-monodepth2, scat-export --average.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <sys/wait.h>

#include "core/checkpoint/checkpoint.h"
#include "core/io/file.h"
#include "core/io/npy.h"
#include "tests/test_util.h"

namespace scat {
namespace {
namespace fs = std::filesystem;
using testing::BinDir;
using testing::TempDir;

using testing::Exec;
using testing::ProcResult;

std::string Bin(const std::string& name) { return BinDir() + "/" + name; }
std::string KittiFrame() {
  return testing::SharedDir() + "/data/kitti_raw_clip/2011_09_26/2011_09_26_drive_clip_sync/image_02/data/0000000000.png";
}

class ToolsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    ProcResult r = Exec(Bin("scat-init-model") + " --output " + (*dir_ / "m.ckpt") + " --kappa 0.7 --seed 3");
    ASSERT_EQ(r.code, 0) << r.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Model() { return *dir_ / "m.ckpt"; }
  static TempDir* dir_;
};
TempDir* ToolsTest::dir_ = nullptr;

TEST_F(ToolsTest, PredictOnARealKittiFrameWritesAllThreeOutputs) {
  SCAT_REQUIRE_SHARED("data/kitti_raw_clip");
  TempDir out;
  ProcResult r = Exec(Bin("scat-predict") + " --model " + Model() + " --input " + KittiFrame() + " --output " + out.path());
  ASSERT_EQ(r.code, 0) << r.output;
  auto depth = ReadNpy(out / "0000000000.npy");
  ASSERT_TRUE(depth.ok()) << depth.status();
  EXPECT_EQ(depth->sizes(), (std::vector<int64_t>{375, 1242}));
  EXPECT_TRUE(torch::isfinite(*depth).all().item<bool>());
  EXPECT_GE(depth->min().item<float>(), 0.1f - 1e-4f);
  EXPECT_LE(depth->max().item<float>(), 100.f + 1e-2f);
  cv::Mat png16 = cv::imread(out / "0000000000_depth.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png16.type(), CV_16UC1);
  EXPECT_EQ(png16.cols, 1242);
  EXPECT_EQ(png16.rows, 375);
  // The PNG holds the same depth, metres × 256.
  EXPECT_NEAR(png16.at<uint16_t>(200, 600) / 256.0, (*depth)[200][600].item<float>(), 1.0 / 256);
  cv::Mat color = cv::imread(out / "0000000000_color.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(color.type(), CV_8UC3);
  EXPECT_EQ(color.size(), png16.size());
}

TEST_F(ToolsTest, PredictOnAFolderWithOneBadFileReportsItAndDoesTheRest) {
  TempDir in, out;
  cv::Mat img(100, 200, CV_8UC3, cv::Scalar(10, 80, 160));
  ASSERT_TRUE(cv::imwrite(in / "good.png", img));
  ASSERT_TRUE(WriteFileAtomic(in / "broken.png", "\x89PNG\r\n\x1a\n not really").ok());
  ProcResult r = Exec(Bin("scat-predict") + " --model " + Model() + " --input " + in.path() + " --output " + out.path() +
               " --format npy");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("broken.png"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("INVALID_ARGUMENT"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out / "good.npy"));
  EXPECT_FALSE(fs::exists(out / "good_depth.png"));  // only the asked format
}

TEST_F(ToolsTest, PredictRefusesMissingAndTruncatedModels) {
  TempDir out;
  cv::Mat img(64, 64, CV_8UC3, cv::Scalar::all(100));
  ASSERT_TRUE(cv::imwrite(out / "x.png", img));
  ProcResult missing = Exec(Bin("scat-predict") + " --model /nonexistent.ckpt --input " + (out / "x.png") + " --output " + out.path());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.output.find("NOT_FOUND"), std::string::npos) << missing.output;

  auto bytes = ReadFile(Model());
  ASSERT_TRUE(bytes.ok());
  ASSERT_TRUE(WriteFileAtomic(out / "cut.ckpt", bytes->substr(0, bytes->size() / 2)).ok());
  ProcResult cut = Exec(Bin("scat-predict") + " --model " + (out / "cut.ckpt") + " --input " + (out / "x.png") + " --output " + out.path());
  EXPECT_EQ(cut.code, 2);
  EXPECT_NE(cut.output.find("DATA_LOSS"), std::string::npos) << cut.output;

  ProcResult noinput = Exec(Bin("scat-predict") + " --model " + Model() + " --input /nonexistent.png --output " + out.path());
  EXPECT_EQ(noinput.code, 2);
  EXPECT_NE(noinput.output.find("input not found"), std::string::npos) << noinput.output;
}

TEST_F(ToolsTest, InspectPrintsTheMetadata) {
  ProcResult r = Exec(Bin("scat-inspect") + " " + Model());
  ASSERT_EQ(r.code, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["architecture"]["kappa"], 0.7);
  EXPECT_EQ(j["architecture"]["num_layers"], 18);
  EXPECT_EQ(j["training"]["mode"], "init");
  EXPECT_EQ(j["weights_sha256"].get<std::string>().size(), 64u);
}

TEST_F(ToolsTest, ImportMonodepth2ThenPredict) {
  SCAT_REQUIRE_SHARED("data/monodepth2_reference");
  const std::string ref = testing::SharedDir() + "/data/monodepth2_reference/";
  TempDir out;
  ProcResult imp = Exec(Bin("scat-import-monodepth2") + " --encoder " + ref + "encoder.pth --depth " + ref +
                 "depth.pth --pose-encoder " + ref + "pose_encoder.pth --pose " + ref + "pose.pth --output " +
                 (out / "md2.ckpt"));
  ASSERT_EQ(imp.code, 0) << imp.output;
  ProcResult info = Exec(Bin("scat-inspect") + " " + (out / "md2.ckpt"));
  ASSERT_EQ(info.code, 0) << info.output;
  auto j = nlohmann::json::parse(info.output);
  EXPECT_EQ(j["training"]["mode"], "imported");
  EXPECT_EQ(j["has_pose"], true);
  cv::Mat img(192, 640, CV_8UC3, cv::Scalar(30, 90, 150));
  ASSERT_TRUE(cv::imwrite(out / "f.png", img));
  ProcResult pred = Exec(Bin("scat-predict") + " --model " + (out / "md2.ckpt") + " --input " + (out / "f.png") +
                  " --output " + out.path() + " --format png16");
  EXPECT_EQ(pred.code, 0) << pred.output;
  EXPECT_TRUE(fs::exists(out / "f_depth.png"));
}

}  // namespace
}  // namespace scat

namespace scat {
namespace {

// scat-export --average: the uniform weight average of runs of one architecture (a model
// soup), refused for checkpoints whose tensors differ.
TEST(ExportAverageTest, TheSoupHoldsTheMeanOfTheInputsAndRefusesAnotherArchitecture) {
  testing::TempDir dir;
  for (int seed : {3, 4, 5}) {
    auto r = testing::Exec(testing::BinDir() + "/scat-init-model --output " + (dir / ("m" + std::to_string(seed) + ".ckpt")) +
                           " --seed " + std::to_string(seed));
    ASSERT_EQ(r.code, 0) << r.output;
  }
  auto r = testing::Exec(testing::BinDir() + "/scat-export --model " + (dir / "m3.ckpt") + " --average " + (dir / "m4.ckpt") +
                         " --average " + (dir / "m5.ckpt") + " --output " + (dir / "soup.ckpt"));
  ASSERT_EQ(r.code, 0) << r.output;
  auto soup = ReadCheckpoint(dir / "soup.ckpt");
  ASSERT_TRUE(soup.ok()) << soup.status();
  std::vector<Checkpoint> in;
  for (int seed : {3, 4, 5}) in.push_back(ReadCheckpoint(dir / ("m" + std::to_string(seed) + ".ckpt")).value());
  int floats = 0;
  for (const auto& [name, t] : soup->tensors) {
    std::vector<torch::Tensor> parts;
    for (const auto& c : in)
      for (const auto& [n, u] : c.tensors)
        if (n == name) parts.push_back(u);
    ASSERT_EQ(parts.size(), 3u) << name;
    if (!t.is_floating_point()) {
      EXPECT_TRUE(torch::equal(t, parts[0])) << name;
      continue;
    }
    const auto mean = (parts[0].to(torch::kDouble) + parts[1].to(torch::kDouble) + parts[2].to(torch::kDouble)) / 3;
    EXPECT_TRUE(torch::allclose(t.to(torch::kDouble), mean, 1e-6, 1e-7)) << name;
    ++floats;
  }
  EXPECT_GT(floats, 100);
  EXPECT_EQ(soup->metadata.hyperparameters["export"]["averaged_with_sha256"].size(), 2u);

  auto other = testing::Exec(testing::BinDir() + "/scat-init-model --output " + (dir / "wide.ckpt") + " --width 320 --layers 34");
  ASSERT_EQ(other.code, 0) << other.output;
  auto bad = testing::Exec(testing::BinDir() + "/scat-export --model " + (dir / "m3.ckpt") + " --average " + (dir / "wide.ckpt") +
                           " --output " + (dir / "bad.ckpt"));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("only runs of one architecture can be averaged"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.ckpt"));
}

}  // namespace
}  // namespace scat
