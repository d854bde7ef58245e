// End-to-end tests of build/bin/scat-eval on a small TinyCity set (scat-synth, 2 drives x 4
// frames at 128x64) with an untrained model (scat-init-model): outputs, --store, the
// robustness path, the baseline matching the library, and the error exits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include "core/checkpoint/checkpoint.h"
#include "core/io/file.h"
#include "core/io/image.h"
#include "core/kitti/split.h"
#include "tests/test_util.h"
#include "trainer/eval/evaluator.h"

namespace scat::eval {
namespace {
using scat::testing::BinDir;
using scat::testing::TempDir;

using scat::testing::Exec;
using scat::testing::ProcResult;

std::string Bin(const std::string& name) { return BinDir() + "/" + name; }

nlohmann::json ReadJson(const std::string& path) {
  auto text = ReadFile(path);
  EXPECT_TRUE(text.ok()) << text.status();
  return text.ok() ? nlohmann::json::parse(*text) : nlohmann::json();
}

const char* const kMetricKeys[] = {"abs_rel", "sq_rel", "rmse", "rmse_log", "a1", "a2", "a3"};

class EvalToolTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    ProcResult r = Exec(Bin("scat-synth") + " --output " + Data() +
                        " --sequences 2 --frames 4 --width 128 --height 64 --seed 5 --threads 2");
    ASSERT_EQ(r.code, 0) << r.output;
    r = Exec(Bin("scat-init-model") + " --output " + Model() + " --width 128 --height 64 --seed 1");
    ASSERT_EQ(r.code, 0) << r.output;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Data() { return *dir_ / "tinycity"; }
  static std::string Split() { return *dir_ / "tinycity/splits/test_files.txt"; }
  static std::string Model() { return *dir_ / "m.ckpt"; }
  static std::string Eval() { return Bin("scat-eval") + " --data " + Data() + " --gt annotated --threads 2"; }
  static TempDir* dir_;
};
TempDir* EvalToolTest::dir_ = nullptr;

TEST_F(EvalToolTest, ModelEvaluationWritesReportJsonAndStoresIntoTheCheckpoint) {
  TempDir out;
  const std::string ckpt = out / "m.ckpt";
  std::filesystem::copy_file(Model(), ckpt);
  ProcResult r = Exec(Eval() + " --model " + ckpt + " --split " + Split() + " --report " + (out / "r.md") +
                          " --json " + (out / "r.json") + " --store --batch 3",
                      out / "stdout.md");
  ASSERT_EQ(r.code, 0) << r.output;
  nlohmann::json j = ReadJson(out / "r.json");
  for (const char* k : kMetricKeys) {
    ASSERT_TRUE(j.contains(k) && j[k].is_number()) << k << "\n" << j.dump(2);
    EXPECT_TRUE(std::isfinite(j[k].get<double>())) << k;
  }
  EXPECT_GT(j["abs_rel"].get<double>(), 0);
  EXPECT_LE(j["a1"].get<double>(), 1);
  auto split = kitti::ReadSplitFile(Split());
  ASSERT_TRUE(split.ok());
  EXPECT_EQ(j["num_images"].get<int>(), int(split->size()));
  EXPECT_EQ(j["per_image"].size(), split->size());
  EXPECT_EQ(j["gt"], "annotated");

  auto stdout_md = ReadFile(out / "stdout.md"), report = ReadFile(out / "r.md");
  ASSERT_TRUE(stdout_md.ok() && report.ok());
  EXPECT_EQ(*stdout_md, *report);
  EXPECT_NE(report->find("| | abs_rel ↓ |"), std::string::npos) << *report;
  EXPECT_NE(report->find("| m | "), std::string::npos) << *report;

  auto meta = ReadCheckpointMetadata(ckpt);
  ASSERT_TRUE(meta.ok()) << meta.status();
  ASSERT_TRUE(meta->evaluation.contains("test_files_annotated")) << meta->evaluation.dump(2);
  EXPECT_DOUBLE_EQ(meta->evaluation["test_files_annotated"]["abs_rel"].get<double>(), j["abs_rel"].get<double>());
  // The stored checkpoint still loads as a model.
  ProcResult again = Exec(Eval() + " --model " + ckpt + " --split " + Split());
  EXPECT_EQ(again.code, 0) << again.output;
}

// --no-median-scaling compares the model's depth in metres (depth_scale included) as it is:
// the library's numbers without median scaling, changed by the checkpoint's depth_scale,
// which median scaling cancels.
TEST_F(EvalToolTest, NoMedianScalingUsesTheCheckpointsDepthScale) {
  TempDir out;
  const std::string scaled = out / "scaled.ckpt";
  ProcResult r = Exec(Bin("scat-export") + " --model " + Model() + " --output " + scaled + " --depth-scale 5.4");
  ASSERT_EQ(r.code, 0) << r.output;
  auto abs_rel = [&](const std::string& model, const std::string& flags) {
    ProcResult e = Exec(Eval() + " --model " + model + " --split " + Split() + flags + " --json " + (out / "e.json"));
    EXPECT_EQ(e.code, 0) << e.output;
    nlohmann::json j = ReadJson(out / "e.json");
    EXPECT_EQ(j["median_scaling"].get<bool>(), flags.empty());
    if (!flags.empty()) {
      EXPECT_NE(e.output.find("no median scaling"), std::string::npos) << e.output;
    }
    return j["abs_rel"].get<double>();
  };
  const double median = abs_rel(Model(), ""), median_scaled = abs_rel(scaled, "");
  const double raw = abs_rel(Model(), " --no-median-scaling"), raw_scaled = abs_rel(scaled, " --no-median-scaling");
  EXPECT_NEAR(median, median_scaled, 1e-6);
  EXPECT_GT(std::abs(raw - raw_scaled), 0.05) << raw << " " << raw_scaled;
  auto est = DepthEstimator::Create(scaled, {});
  ASSERT_TRUE(est.ok()) << est.status();
  auto split = kitti::ReadSplitFile(Split());
  ASSERT_TRUE(split.ok());
  EvaluationOptions o;
  o.eigen.median_scaling = false;
  auto lib = EvaluateWith(EstimatorDisparity(**est), RawImages(Data()), Data(), *split, o);
  ASSERT_TRUE(lib.ok()) << lib.status();
  EXPECT_NEAR(raw_scaled, lib->ToJson()["abs_rel"].get<double>(), 1e-9);
  // A baseline has no depth in metres to compare.
  r = Exec(Eval() + " --baseline median --split " + Split() + " --no-median-scaling");
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("--no-median-scaling requires --model"), std::string::npos) << r.output;
  // KITTI-C's CE references are median-scaled: no metric robustness evaluation.
  r = Exec(Eval() + " --model " + scaled + " --split " + Split() + " --no-median-scaling --corruptions fog");
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("excludes"), std::string::npos) << r.output;
}

TEST_F(EvalToolTest, MedianBaselineMatchesTheLibrary) {
  TempDir out;
  ProcResult r = Exec(Eval() + " --baseline median --split " + Split() + " --json " + (out / "b.json"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("| median baseline |"), std::string::npos) << r.output;
  nlohmann::json j = ReadJson(out / "b.json");
  auto split = kitti::ReadSplitFile(Split());
  ASSERT_TRUE(split.ok());
  auto lib = EvaluateMedianBaseline(Data(), *split);
  ASSERT_TRUE(lib.ok()) << lib.status();
  for (const char* k : kMetricKeys) EXPECT_DOUBLE_EQ(j[k].get<double>(), lib->ToJson()[k].get<double>()) << k;
}

TEST_F(EvalToolTest, RobustnessWritesTablesJsonAndChartAndReadsItsOwnReportAsReference) {
  TempDir out;
  ProcResult r = Exec(Eval() + " --model " + Model() + " --split " + Split() +
                      " --corruptions brightness,jpeg_compression --severities 1,3 --json " + (out / "r.json") +
                      " --chart " + (out / "rr.png"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("| Clean | Bright | JPEG |"), std::string::npos) << r.output;
  nlohmann::json j = ReadJson(out / "r.json");
  ASSERT_TRUE(j.contains("robustness")) << j.dump(2);
  EXPECT_TRUE(std::isfinite(j["robustness"]["mce"].get<double>()));
  EXPECT_TRUE(std::isfinite(j["robustness"]["mrr"].get<double>()));
  EXPECT_EQ(j["robustness"]["cases"].size(), 4u);
  auto chart = ReadImage(out / "rr.png");
  ASSERT_TRUE(chart.ok()) << chart.status();
  EXPECT_EQ(chart->cols, 1200);

  // The same model against its own report: every CE is 100 %.
  r = Exec(Eval() + " --model " + Model() + " --split " + Split() +
           " --corruptions brightness,jpeg_compression --severities 1,3 --ce-reference " + (out / "r.json") +
           " --json " + (out / "self.json"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NEAR(ReadJson(out / "self.json")["robustness"]["mce"].get<double>(), 100.0, 1e-9);
}

TEST_F(EvalToolTest, ErrorsExitNonZeroWithAClearMessage) {
  TempDir out;
  ProcResult r = Exec(Eval() + " --model " + Model() + " --split " + (out / "none.txt"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("none.txt"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("NOT_FOUND"), std::string::npos) << r.output;

  // A frame without ground truth: the missing PNG is named.
  ASSERT_TRUE(WriteFileAtomic(out / "bad.txt", "2000_01_01/2000_01_01_drive_0001_sync 99 l\n").ok());
  r = Exec(Eval() + " --baseline median --split " + (out / "bad.txt"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("0000000099.png"), std::string::npos) << r.output;

  r = Exec(Eval() + " --model " + Model() + " --split " + Split() + " --corruptions fog,haze");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("haze"), std::string::npos) << r.output;

  // TinyCity has no LiDAR.
  r = Exec(Bin("scat-eval") + " --baseline median --data " + Data() + " --split " + Split() + " --gt velodyne");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.output.find("velodyne_points"), std::string::npos) << r.output;

  r = Exec(Eval() + " --split " + Split());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--baseline median"), std::string::npos) << r.output;

  r = Exec(Eval() + " --model " + (out / "missing.ckpt") + " --split " + Split());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("missing.ckpt"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace scat::eval
