// trainer/eval/evaluator: the Eigen loop against hand-computed errors on a two-frame fixture,
// the median baseline, a fake model through DepthEstimator, JSON/Markdown, entry selection
// and the errors; the median baseline on the real KITTI clip (skipped without ../shared).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/estimator/depth_estimator.h"
#include "core/kitti/layout.h"
#include "tests/test_util.h"
#include "tests/trainer/eval/fixture.h"
#include "trainer/eval/evaluator.h"
#include "trainer/eval/ground_truth.h"

namespace scat::eval {
namespace {
using scat::testing::TempDir;
using testing::FakeModel;
using testing::WriteTinyDataset;

// The fixture's errors when every pixel is predicted at the image's median ground truth
// (frame 0: 2, 4, 8 m against 4 m; frame 1: 10, 10, 10, 20 m against 10 m).
metrics::DepthErrors HandComputedMedianErrors() {
  const double ln2 = std::log(2.0);
  metrics::DepthErrors e;
  e.abs_rel = (0.5 + 0.125) / 2;
  e.sq_rel = (4.0 / 3 + 1.25) / 2;
  e.rmse = (std::sqrt(20.0 / 3) + 5) / 2;
  e.rmse_log = (ln2 * std::sqrt(2.0 / 3) + ln2 / 2) / 2;
  e.a1 = e.a2 = e.a3 = (1.0 / 3 + 3.0 / 4) / 2;
  return e;
}

void ExpectErrorsNear(const metrics::DepthErrors& a, const metrics::DepthErrors& b, double tol = 1e-9) {
  EXPECT_NEAR(a.abs_rel, b.abs_rel, tol);
  EXPECT_NEAR(a.sq_rel, b.sq_rel, tol);
  EXPECT_NEAR(a.rmse, b.rmse, tol);
  EXPECT_NEAR(a.rmse_log, b.rmse_log, tol);
  EXPECT_NEAR(a.a1, b.a1, tol);
  EXPECT_NEAR(a.a2, b.a2, tol);
  EXPECT_NEAR(a.a3, b.a3, tol);
}

TEST(EvaluatorTest, MedianBaselineMatchesHandComputedErrors) {
  TempDir dir;
  auto entries = WriteTinyDataset(dir.path());
  auto r = EvaluateMedianBaseline(dir.path(), entries);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->num_images, 2);
  ASSERT_EQ(r->per_image.size(), 2u);
  EXPECT_EQ(r->per_image[1].entry, entries[1]);
  EXPECT_NEAR(r->per_image[0].errors.abs_rel, 0.5, 1e-12);
  EXPECT_NEAR(r->per_image[1].errors.abs_rel, 0.125, 1e-12);
  ExpectErrorsNear(r->mean, HandComputedMedianErrors());
  EXPECT_GE(r->seconds, 0);
}

TEST(EvaluatorTest, NearRangeAndScaleStatisticsByHand) {
  TempDir dir;
  auto entries = WriteTinyDataset(dir.path());
  // Frame 0: gt 2, 4, 8 scaled to 4 (scale 4): all near, abs_rel 0.5. Frame 1: gt 10, 10,
  // 10 near and 20 far, scaled to 10 (scale 10): near abs_rel 0.
  auto r = EvaluateMedianBaseline(dir.path(), entries);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->near_images, 2);
  EXPECT_EQ(r->near_max_depth, 15);
  EXPECT_EQ(r->per_image[0].near_pixels, 3);
  EXPECT_EQ(r->per_image[1].near_pixels, 3);
  EXPECT_NEAR(r->per_image[0].near.abs_rel, 0.5, 1e-12);
  EXPECT_NEAR(r->per_image[1].near.abs_rel, 0.0, 1e-12);
  EXPECT_NEAR(r->near_mean.abs_rel, 0.25, 1e-12);
  EXPECT_NEAR(r->per_image[0].scale, 4.0, 1e-12);
  EXPECT_NEAR(r->per_image[1].scale, 10.0, 1e-12);
  EXPECT_NEAR(r->scale.mean, 7.0, 1e-12);
  EXPECT_NEAR(r->scale.stddev, 3.0, 1e-9);
  EXPECT_NEAR(r->scale.cv, 3.0 / 7.0, 1e-9);
  EXPECT_EQ(r->scale.min, 4.0);
  EXPECT_EQ(r->scale.max, 10.0);
  const nlohmann::json j = r->RangesToJson();
  EXPECT_NEAR(j["near"]["abs_rel"].get<double>(), 0.25, 1e-12);
  EXPECT_EQ(j["near"]["images"].get<int>(), 2);
  EXPECT_NEAR(j["scale"]["std"].get<double>(), 3.0, 1e-9);
  EXPECT_NE(r->ToMarkdown("m").find("| m, gt < 15 m | 0.250 |"), std::string::npos) << r->ToMarkdown("m");
  // Below 9 m only frame 0 has near pixels; with the range off there is no near row.
  EvaluationOptions o;
  o.eigen.near_max_depth = 9;
  auto n9 = EvaluateMedianBaseline(dir.path(), entries, o);
  ASSERT_TRUE(n9.ok());
  EXPECT_EQ(n9->near_images, 1);
  EXPECT_NEAR(n9->near_mean.abs_rel, 0.5, 1e-12);
  o.eigen.near_max_depth = 0;
  auto off = EvaluateMedianBaseline(dir.path(), entries, o);
  ASSERT_TRUE(off.ok());
  EXPECT_EQ(off->near_images, 0);
  EXPECT_FALSE(off->RangesToJson().contains("near"));
  EXPECT_EQ(off->ToMarkdown("m").find("gt <"), std::string::npos);
}

TEST(EvaluatorTest, AConstantModelThroughTheEstimatorEqualsTheBaseline) {
  TempDir dir;
  auto entries = WriteTinyDataset(dir.path());
  auto est = DepthEstimator::Create(std::make_shared<FakeModel>(testing::ZeroDisparity));
  ASSERT_TRUE(est.ok());
  EvaluationOptions o;
  o.batch_size = 1;  // two predict calls
  auto r = EvaluateDepth(**est, dir.path(), entries, o);
  ASSERT_TRUE(r.ok()) << r.status();
  ExpectErrorsNear(r->mean, HandComputedMedianErrors(), 1e-6);
}

TEST(EvaluatorTest, WithoutMedianScalingTheModelsDepthIsUsedAsIs) {
  TempDir dir;
  auto entries = WriteTinyDataset(dir.path());
  // Sigmoid 0 is depth = max_depth = 4 m: frame 0 as with the median; frame 1 is 4 m against
  // 10, 10, 10, 20 m: abs_rel (3 * 0.6 + 0.8) / 4 = 0.65, no pixel within 1.25^3.
  auto est = DepthEstimator::Create(std::make_shared<FakeModel>(testing::ZeroDisparity, 0.1, 4.0));
  ASSERT_TRUE(est.ok());
  EvaluationOptions o;
  o.eigen.median_scaling = false;
  auto r = EvaluateDepth(**est, dir.path(), entries, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_NEAR(r->per_image[0].errors.abs_rel, 0.5, 1e-6);
  EXPECT_NEAR(r->per_image[1].errors.abs_rel, 0.65, 1e-6);
  EXPECT_NEAR(r->per_image[1].errors.a3, 0.0, 1e-12);
  EXPECT_NEAR(r->mean.abs_rel, 0.575, 1e-6);
}

TEST(EvaluatorTest, JsonHasExactlyTheSevenMetricKeysAndRoundTrips) {
  EvaluationResult r;
  r.mean = HandComputedMedianErrors();
  nlohmann::json j = r.ToJson();
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"a1", "a2", "a3", "abs_rel", "rmse", "rmse_log", "sq_rel"}));
  EXPECT_DOUBLE_EQ(j["abs_rel"].get<double>(), 0.3125);
  auto back = ErrorsFromJson(j);
  ASSERT_TRUE(back.ok());
  ExpectErrorsNear(*back, r.mean, 0);
  j.erase("rmse");
  EXPECT_EQ(ErrorsFromJson(j).status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(ErrorsFromJson(j).status().message().find("rmse"), std::string::npos);
}

TEST(EvaluatorTest, MarkdownTableHasAHeaderAndOneRowPerModel) {
  metrics::DepthErrors a = HandComputedMedianErrors(), b;
  b.abs_rel = 0.1234;
  b.a1 = 0.9;
  const std::string md = ErrorsMarkdownTable({{"median baseline", a}, {"scat", b}});
  EXPECT_EQ(md.rfind("| | abs_rel", 0), 0u) << md;
  EXPECT_NE(md.find("| median baseline | 0.31"), std::string::npos) << md;
  EXPECT_NE(md.find("| scat | 0.123 | 0.000 | 0.000 | 0.000 | 0.900 |"), std::string::npos) << md;
  EXPECT_EQ(std::count(md.begin(), md.end(), '\n'), 4);
}

TEST(EvaluatorTest, MaxImagesTakesEvenlySpacedEntries) {
  std::vector<kitti::SplitEntry> all;
  for (int i = 0; i < 10; ++i) all.push_back({"d/f", i, 'l'});
  auto some = SelectEntries(all, 3);
  ASSERT_EQ(some.size(), 3u);
  EXPECT_EQ(some[0].frame, 0);
  EXPECT_EQ(some[1].frame, 3);
  EXPECT_EQ(some[2].frame, 6);
  EXPECT_EQ(SelectEntries(all, 0).size(), 10u);
  EXPECT_EQ(SelectEntries(all, 50).size(), 10u);

  TempDir dir;
  auto entries = WriteTinyDataset(dir.path());
  EvaluationOptions o;
  o.max_images = 1;
  auto r = EvaluateMedianBaseline(dir.path(), entries, o);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->num_images, 1);
  EXPECT_NEAR(r->mean.abs_rel, 0.5, 1e-12);
}

TEST(EvaluatorTest, ProgressIsReportedPerBatch) {
  TempDir dir;
  auto entries = WriteTinyDataset(dir.path());
  std::vector<std::pair<int, int>> calls;
  EvaluationOptions o;
  o.batch_size = 1;
  o.progress = [&](int done, int total) { calls.push_back({done, total}); };
  ASSERT_TRUE(EvaluateMedianBaseline(dir.path(), entries, o).ok());
  EXPECT_EQ(calls, (std::vector<std::pair<int, int>>{{1, 2}, {2, 2}}));
}

TEST(EvaluatorTest, MissingFilesAreNotFoundNamingThePath) {
  TempDir dir;
  auto entries = WriteTinyDataset(dir.path());
  std::filesystem::remove(kitti::DepthGtPath(dir.path(), testing::kFolder, 1));
  auto r = EvaluateMedianBaseline(dir.path(), entries);
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("proj_depth/groundtruth/image_02/0000000001.png"), std::string::npos)
      << r.status();
  std::filesystem::remove(kitti::ImagePath(dir.path(), testing::kFolder, 0));
  r = EvaluateMedianBaseline(dir.path(), entries);
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("image_02/data/0000000000.png"), std::string::npos) << r.status();
  // No LiDAR in this dataset.
  EvaluationOptions o;
  o.gt = GtSource::kVelodyne;
  auto v = EvaluateMedianBaseline(dir.path(), {entries[1]}, o);
  EXPECT_EQ(v.status().code(), StatusCode::kNotFound);
}

TEST(EvaluatorTest, RefusesEmptySplitsBadBatchesEmptyGroundTruthAndShortPredictions) {
  TempDir dir;
  auto entries = WriteTinyDataset(dir.path());
  EXPECT_EQ(EvaluateMedianBaseline(dir.path(), {}).status().code(), StatusCode::kInvalidArgument);
  EvaluationOptions bad;
  bad.batch_size = 0;
  EXPECT_EQ(EvaluateMedianBaseline(dir.path(), entries, bad).status().code(), StatusCode::kInvalidArgument);

  DisparityFn short_fn = [](const std::vector<cv::Mat>&) -> StatusOr<std::vector<cv::Mat>> {
    return std::vector<cv::Mat>{};
  };
  EXPECT_EQ(EvaluateWith(short_fn, RawImages(dir.path()), dir.path(), entries).status().code(),
            StatusCode::kInvalidArgument);

  // A frame whose ground truth is all beyond 80 m has nothing to evaluate: named.
  cv::Mat far(32, 64, CV_32F, cv::Scalar(120.f));
  ASSERT_TRUE(WriteDepthPng(kitti::DepthGtPath(dir.path(), testing::kFolder, 1), far).ok());
  auto r = EvaluateMedianBaseline(dir.path(), entries);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find(EntryName(entries[1])), std::string::npos) << r.status();
}

TEST(GroundTruthTest, ParsesItsNames) {
  EXPECT_EQ(*ParseGtSource("velodyne"), GtSource::kVelodyne);
  EXPECT_EQ(*ParseGtSource("annotated"), GtSource::kAnnotated);
  EXPECT_EQ(ParseGtSource("lidar").status().code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(GtSourceName(GtSource::kVelodyne), "velodyne");
}

TEST(EvaluatorTest, MedianBaselineOnTheRealClipWithLidarGroundTruth) {
  SCAT_REQUIRE_SHARED("data/kitti_raw_clip");
  const std::string root = scat::testing::SharedDir() + "/data/kitti_raw_clip";
  std::vector<kitti::SplitEntry> entries;
  for (int f = 0; f < 15; ++f) entries.push_back({"2011_09_26/2011_09_26_drive_clip_sync", f, 'l'});
  EvaluationOptions o;
  o.gt = GtSource::kVelodyne;
  auto r = EvaluateMedianBaseline(root, entries, o);
  ASSERT_TRUE(r.ok()) << r.status();
  // Measured (regression values; a median guess is poor: KITTI depths span 3-80 m).
  EXPECT_NEAR(r->mean.abs_rel, 0.39282, 1e-4);
  EXPECT_NEAR(r->mean.a1, 0.38202, 1e-4);
  EXPECT_NEAR(r->mean.rmse, 10.368, 1e-3);
}

}  // namespace
}  // namespace scat::eval
