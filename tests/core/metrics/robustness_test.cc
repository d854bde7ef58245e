// RoboDepth metrics (DEE, CE, RR, mCE, mRR) and the Eigen depth errors.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>

#include "core/metrics/depth_errors.h"
#include "core/metrics/robustness.h"

namespace scat::metrics {
namespace {

TEST(RobustnessTest, MonoDepth2AgainstItselfGivesTheRoboDepthNumbers) {
  auto s = ComputeRobustnessFromDee(MonoDepth2DeeTable());
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_EQ(s->corruptions.size(), 18u);
  EXPECT_NEAR(s->mce, 100.00, 0.005);
  EXPECT_NEAR(s->mrr, 84.46, 0.005);
  EXPECT_EQ(s->corruptions.front().corruption, "brightness");  // Table 1 order
  EXPECT_EQ(s->corruptions.back().corruption, "jpeg_compression");
}

TEST(RobustnessTest, HandComputationOnMadeUpNumbers) {
  // Reference: clean .2, fog .4, snow .5. Model: clean abs_rel .1 a1 .9 -> DEE .1.
  // fog severities: abs_rel .2,.3,.4 (mean .3), a1 .8,.7,.6 (mean .7) -> DEE (.3-.7+1)/2 = .3.
  // snow: abs_rel .1234 x2 (mean .1234 -> .123), a1 .8766 (-> .877) -> DEE .123.
  // CE: fog .3/.4 = .75, snow .123/.5 = .246 -> mCE 49.8.
  // RR: fog .7/.9, snow .877/.9 -> mRR (0.777778 + 0.974444)/2 = 87.6111.
  DeeTable ref{0.2, {{"fog", 0.4}, {"snow", 0.5}}};
  std::vector<CorruptionScores> scores = {
      {"fog", {{.2, .8}, {.3, .7}, {.4, .6}}},
      {"snow", {{.1234, .8766}, {.1234, .8766}}},
  };
  auto s = ComputeRobustness({0.1, 0.9}, scores, ref);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_NEAR(s->dee_clean, 0.1, 1e-12);
  ASSERT_EQ(s->corruptions.size(), 2u);
  EXPECT_NEAR(s->corruptions[0].abs_rel, 0.3, 1e-12);
  EXPECT_NEAR(s->corruptions[0].dee, 0.3, 1e-12);
  EXPECT_NEAR(s->corruptions[0].ce, 0.75, 1e-12);
  EXPECT_NEAR(s->corruptions[0].rr, 0.7 / 0.9, 1e-12);
  EXPECT_NEAR(s->corruptions[1].abs_rel, 0.123, 1e-12);
  EXPECT_NEAR(s->corruptions[1].a1, 0.877, 1e-12);
  EXPECT_NEAR(s->corruptions[1].dee, 0.123, 1e-12);
  EXPECT_NEAR(s->mce, 100 * (0.75 + 0.246) / 2, 1e-9);
  EXPECT_NEAR(s->mrr, 100 * (0.7 / 0.9 + 0.877 / 0.9) / 2, 1e-9);
}

TEST(RobustnessTest, ErrorsAndJsonRoundTrip) {
  EXPECT_EQ(ComputeRobustness({0.1, 0.9}, {}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeRobustness({0.1, 0.9}, {{"rain", {{0.1, 0.9}}}}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeRobustness({0.1, 0.9}, {{"fog", {}}}).status().code(), StatusCode::kInvalidArgument);
  auto s = ComputeRobustnessFromDee(MonoDepth2DeeTable());
  ASSERT_TRUE(s.ok());
  auto back = DeeTableFromJson(RobustnessToJson(*s));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_DOUBLE_EQ(back->clean, 0.119);
  EXPECT_DOUBLE_EQ(back->corruption.at("snow"), 0.511);
  EXPECT_EQ(DeeTableFromJson(nlohmann::json::object()).status().code(), StatusCode::kInvalidArgument);
  EXPECT_DOUBLE_EQ(Dee(0.119, 0.881), 0.119);
  EXPECT_DOUBLE_EQ(Round3(0.12345), 0.123);
}

TEST(DepthErrorsTest, HandComputedErrors) {
  // gt 2, 4; pred 1, 4: abs_rel (0.5 + 0)/2, sq_rel (0.5 + 0)/2, rmse sqrt(1/2), a1 1/2.
  auto e = ComputeDepthErrors({2, 4}, {1, 4});
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e->abs_rel, 0.25, 1e-12);
  EXPECT_NEAR(e->sq_rel, 0.25, 1e-12);
  EXPECT_NEAR(e->rmse, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(e->rmse_log, std::sqrt(std::log(2.0) * std::log(2.0) / 2), 1e-12);
  EXPECT_NEAR(e->a1, 0.5, 1e-12);
  EXPECT_NEAR(e->a3, 0.5, 1e-12);  // 2 > 1.25^3
  EXPECT_EQ(ComputeDepthErrors({}, {}).status().code(), StatusCode::kInvalidArgument);
}

TEST(DepthErrorsTest, MedianScalingMakesAScaledPredictionPerfect) {
  cv::Mat gt(40, 100, CV_32F), disp(20, 50, CV_32F, cv::Scalar(0.25f));  // depth 4 everywhere
  gt.setTo(10.0f);
  gt.at<float>(0, 0) = 0;     // invalid, and outside the crop anyway
  gt.at<float>(30, 50) = 90;  // beyond max depth: ignored
  auto e = EvaluateDisparity(gt, disp);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_NEAR(e->abs_rel, 0, 1e-6);
  EXPECT_NEAR(e->a1, 1, 1e-12);
  EigenEvalOptions raw;
  raw.median_scaling = false;
  auto r = EvaluateDisparity(gt, disp, raw);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->abs_rel, 0.6, 1e-6);  // |10 - 4| / 10
  EXPECT_EQ(EvaluateDisparity(cv::Mat(4, 4, CV_32F, cv::Scalar(0)), disp).status().code(),
            StatusCode::kInvalidArgument);
  auto m = MeanErrors({*e, *r});
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m->abs_rel, 0.3, 1e-6);
}

}  // namespace
}  // namespace scat::metrics
