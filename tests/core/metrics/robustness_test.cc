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

TEST(DepthErrorsTest, NearRangeAndScaleByHand) {
  // Rows of the crop hold 5 m (top half of it) and 20 m (bottom half); the prediction is
  // 4 m everywhere (disparity 0.25).
  cv::Mat gt(40, 100, CV_32F, cv::Scalar(20.0f)), disp(40, 100, CV_32F, cv::Scalar(0.25f));
  const int r0 = int(0.40810811 * 40), r1 = int(0.99189189 * 40), mid = (r0 + r1) / 2;
  gt.rowRange(r0, mid).setTo(5.0f);
  EigenEvalOptions raw;
  raw.median_scaling = false;
  auto e = EvaluateDisparityRanges(gt, disp, raw);
  ASSERT_TRUE(e.ok()) << e.status();
  const int c0 = int(0.03594771 * 100), c1 = int(0.96405229 * 100);
  EXPECT_EQ(e->near_pixels, (mid - r0) * (c1 - c0));
  EXPECT_NEAR(e->near.abs_rel, 0.2, 1e-6);  // |5 - 4| / 5 on the near pixels only
  EXPECT_NEAR(e->near.a1, 0.0, 1e-12);      // 5 / 4 is exactly 1.25, not below it
  EXPECT_NEAR(e->near.a2, 1.0, 1e-12);
  // The scale is median(gt) / median(pred) whatever the scaling: 20 rows of 5 or 20 m.
  const int near_rows = mid - r0, far_rows = r1 - mid;
  const double median_gt = near_rows > far_rows ? 5.0 : (near_rows < far_rows ? 20.0 : 12.5);
  EXPECT_NEAR(e->scale, median_gt / 4.0, 1e-6);
  // With median scaling the near pixels are scaled by the whole image's factor.
  auto m = EvaluateDisparityRanges(gt, disp);
  ASSERT_TRUE(m.ok());
  const double scaled = 4.0 * median_gt / 4.0;
  EXPECT_NEAR(m->near.abs_rel, std::fabs(5.0 - scaled) / 5.0, 1e-6);
  EXPECT_NEAR(m->all.abs_rel, EvaluateDisparity(gt, disp)->abs_rel, 1e-12);
  // No near pixel: near_pixels 0; range off: 0 as well.
  cv::Mat far(40, 100, CV_32F, cv::Scalar(30.0f));
  EXPECT_EQ(EvaluateDisparityRanges(far, disp)->near_pixels, 0);
  EigenEvalOptions off;
  off.near_max_depth = 0;
  EXPECT_EQ(EvaluateDisparityRanges(gt, disp, off)->near_pixels, 0);
}

}  // namespace
}  // namespace scat::metrics
