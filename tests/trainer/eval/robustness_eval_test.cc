// trainer/eval/robustness_eval and rr_chart (list parsing is in
// tests/core/metrics/robustness_sweep_test): RR = 1 for a prediction that ignores the image, on-the-fly corruption equal to a KITTI-C folder made the same way, the
// CE reference read back from a report, the tables' column order and the chart.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <atomic>
#include <filesystem>

#include "core/corrupt/corruption.h"
#include "core/io/image.h"
#include "core/kitti/layout.h"
#include "tests/test_util.h"
#include "tests/trainer/eval/fixture.h"
#include "trainer/eval/robustness_eval.h"
#include "trainer/eval/rr_chart.h"

namespace scat::eval {
namespace {
using scat::testing::TempDir;
using testing::FakeModel;
using testing::WriteTinyDataset;

TEST(RobustnessEvalTest, APredictionThatIgnoresTheImageHasResilienceOne) {
  TempDir dir;
  auto entries = WriteTinyDataset(dir.path());
  RobustnessOptions r;
  r.corruptions = {"fog"};
  r.severities = {1};
  auto res = EvaluateRobustness(ConstantDisparity(), dir.path(), entries, {}, r);
  ASSERT_TRUE(res.ok()) << res.status();
  ASSERT_EQ(res->cases.size(), 1u);
  EXPECT_EQ(res->cases[0].corruption, "fog");
  EXPECT_NEAR(res->clean.abs_rel, 0.3125, 1e-12);
  EXPECT_NEAR(res->cases[0].errors.abs_rel, 0.3125, 1e-12);
  ASSERT_EQ(res->summary.corruptions.size(), 1u);
  // DEE = (round3(0.3125) - round3(13/24) + 1) / 2 = (0.313 - 0.542 + 1) / 2.
  EXPECT_NEAR(res->summary.dee_clean, 0.3855, 1e-12);
  EXPECT_NEAR(res->summary.corruptions[0].dee, 0.3855, 1e-12);
  EXPECT_NEAR(res->summary.corruptions[0].rr, 1.0, 1e-12);
  EXPECT_NEAR(res->summary.mrr, 100.0, 1e-9);
  EXPECT_NEAR(res->summary.corruptions[0].ce, 0.3855 / 0.155, 1e-12);  // MonoDepth2's fog DEE
  EXPECT_NEAR(res->kittic_abs_rel, 0.3125, 1e-12);
}

// What scat-corrupt writes: Lanczos to 640x192, corrupt, PNG under <corruption>/<severity>/.
void WriteKittiC(const std::string& raw, const std::string& kittic, const std::vector<kitti::SplitEntry>& entries,
                 const std::string& corruption, int severity) {
  for (const auto& e : entries) {
    cv::Mat bgr = *ReadImage(kitti::ImagePath(raw, e.folder, e.frame, e.side)), rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    cv::Mat c = *corrupt::Corrupt(*corrupt::ResizeLanczos(rgb, 640, 192), corruption, severity);
    cv::cvtColor(c, bgr, cv::COLOR_RGB2BGR);
    ASSERT_TRUE(WritePng(kitti::ImagePath(kittic + "/" + corruption + "/" + std::to_string(severity), e.folder,
                                          e.frame, e.side),
                         bgr)
                    .ok());
  }
}

TEST(RobustnessEvalTest, OnTheFlyCorruptionEqualsAKittiCFolderAndDiffersFromClean) {
  TempDir dir, kittic;
  auto entries = WriteTinyDataset(dir.path());
  WriteKittiC(dir.path(), kittic.path(), entries, "gaussian_noise", 2);
  auto est = DepthEstimator::Create(std::make_shared<FakeModel>(testing::RedDisparity));
  ASSERT_TRUE(est.ok());
  RobustnessOptions r;
  r.corruptions = {"gaussian_noise"};
  r.severities = {2};
  auto fly = EvaluateRobustness(EstimatorDisparity(**est), dir.path(), entries, {}, r);
  ASSERT_TRUE(fly.ok()) << fly.status();
  r.kittic_dir = kittic.path();
  auto folder = EvaluateRobustness(EstimatorDisparity(**est), dir.path(), entries, {}, r);
  ASSERT_TRUE(folder.ok()) << folder.status();
  EXPECT_DOUBLE_EQ(fly->cases[0].errors.abs_rel, folder->cases[0].errors.abs_rel);
  EXPECT_DOUBLE_EQ(fly->cases[0].errors.rmse, folder->cases[0].errors.rmse);
  EXPECT_GT(std::fabs(fly->cases[0].errors.abs_rel - fly->clean.abs_rel), 1e-4);

  // A KITTI-C folder without the severity asked for: NOT_FOUND naming the file.
  r.severities = {3};
  auto missing = EvaluateRobustness(EstimatorDisparity(**est), dir.path(), entries, {}, r);
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("gaussian_noise/3/" + std::string(testing::kFolder)), std::string::npos)
      << missing.status();
}

TEST(RobustnessEvalTest, ACorruptionMissingFromTheReferenceFailsBeforeAnyPrediction) {
  TempDir dir;
  auto entries = WriteTinyDataset(dir.path());
  std::atomic<int> calls{0};
  DisparityFn counting = [&](const std::vector<cv::Mat>& imgs) {
    ++calls;
    return ConstantDisparity()(imgs);
  };
  RobustnessOptions r;
  r.corruptions = {"brightness"};
  r.reference.clean = 0.1;
  r.reference.corruption = {{"fog", 0.2}};
  auto res = EvaluateRobustness(counting, dir.path(), entries, {}, r);
  EXPECT_EQ(res.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(res.status().message().find("brightness"), std::string::npos);
  EXPECT_EQ(calls.load(), 0);
  r.corruptions = {"nope"};
  EXPECT_EQ(EvaluateRobustness(counting, dir.path(), entries, {}, r).status().code(), StatusCode::kInvalidArgument);
}

TEST(RobustnessEvalTest, ReportsReadBackAsTheCeReferenceAndTablesFollowTableOneOrder) {
  TempDir dir;
  auto entries = WriteTinyDataset(dir.path());
  auto est = DepthEstimator::Create(std::make_shared<FakeModel>(testing::RedDisparity));
  ASSERT_TRUE(est.ok());
  RobustnessOptions r;
  r.corruptions = {"pixelate", "brightness"};  // asked out of order
  r.severities = {1, 5};
  r.corrupt_width = r.corrupt_height = 0;  // keep 64x32
  auto res = EvaluateRobustness(EstimatorDisparity(**est), dir.path(), entries, {}, r);
  ASSERT_TRUE(res.ok()) << res.status();
  ASSERT_EQ(res->cases.size(), 4u);
  EXPECT_EQ(res->cases[0].corruption, "brightness");
  EXPECT_EQ(res->cases[1].severity, 5);
  EXPECT_EQ(res->summary.corruptions[1].corruption, "pixelate");

  nlohmann::json j = res->ToJson();
  for (const char* k : {"dee_clean", "mce", "mrr", "corruptions", "kittic_abs_rel", "clean", "cases"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["cases"].size(), 4u);
  // Against itself every CE is 100 %.
  auto self = ReferenceFromReport(nlohmann::json{{"abs_rel", 0.1}, {"robustness", j}});
  ASSERT_TRUE(self.ok()) << self.status();
  EXPECT_DOUBLE_EQ(self->clean, res->summary.dee_clean);
  r.reference = *self;
  auto again = EvaluateRobustness(EstimatorDisparity(**est), dir.path(), entries, {}, r);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_NEAR(again->summary.mce, 100.0, 1e-9);
  EXPECT_FALSE(ReferenceFromReport(nlohmann::json{{"abs_rel", 0.1}}).ok());

  const std::string md = res->ToMarkdown("fake");
  EXPECT_NE(md.find("| fake | Clean | Bright | Pixelate |"), std::string::npos) << md;
  EXPECT_NE(md.find("| mCE ↓ | mRR ↑ | KITTI-C abs_rel ↓"), std::string::npos) << md;
  EXPECT_NE(md.find("| brightness | "), std::string::npos) << md;
  EXPECT_NE(md.find("severity 5"), std::string::npos) << md;
}

TEST(RrChartTest, DrawsOneBarPerCorruptionAndWritesAPng) {
  metrics::RobustnessSummary s;
  s.dee_clean = 0.12;
  s.corruptions = {{"brightness", 0, 0, 0.13, 1.0, 0.99}, {"gaussian_noise", 0, 0, 0.38, 3.0, 0.7}};
  s.mrr = 84.5;
  auto img = DrawRrChart(s);
  ASSERT_TRUE(img.ok()) << img.status();
  EXPECT_EQ(img->size(), cv::Size(1200, 520));
  EXPECT_EQ(img->type(), CV_8UC3);
  // Two slots across x 60..1180: bars centred at x = 340 and 900, their heights in proportion
  // to the RR, in the group colours (weather blue, data & processing green).
  auto bar_height = [&](int x, cv::Vec3b colour) {
    int n = 0;
    for (int y = 0; y < img->rows; ++y) n += img->at<cv::Vec3b>(y, x) == colour;
    return n;
  };
  const int blue = bar_height(340, cv::Vec3b(196, 132, 52)), green = bar_height(900, cv::Vec3b(84, 170, 84));
  ASSERT_GT(blue, 100);
  EXPECT_NEAR(double(green) / blue, 0.70 / 0.99, 0.01);
  TempDir dir;
  ASSERT_TRUE(WriteRrChart(dir / "rr.png", s).ok());
  auto back = ReadImage(dir / "rr.png");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(cv::norm(*back, *img, cv::NORM_INF), 0);
  EXPECT_EQ(DrawRrChart({}).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace scat::eval
