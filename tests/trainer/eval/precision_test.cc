// bf16 inference (DepthEstimatorOptions::precision) against fp32 with the shipped default
// model: on the real KITTI clip frames with LiDAR (frames 0-14, Eigen crop, median scaling)
// and on TinyCity road test frames, abs_rel may change by at most 1 % relative and δ<1.25 by
// at most 0.5 points (issue "Speed against what a user would pick instead"). Skipped where
// the CPU has no native bfloat16; there the refusal itself is checked.
#include <gtest/gtest.h>

#include "core/checkpoint/checkpoint.h"

#include <cmath>

#include "core/estimator/depth_estimator.h"
#include "core/kitti/split.h"
#include "core/model/precision.h"
#include "tests/test_util.h"
#include "trainer/eval/evaluator.h"

namespace scat::eval {
namespace {

constexpr const char* kModel = "models/default.ckpt";

std::unique_ptr<DepthEstimator> Load(const std::string& precision) {
  DepthEstimatorOptions o;
  o.precision = precision;
  auto e = DepthEstimator::Create(kModel, o);
  EXPECT_TRUE(e.ok()) << e.status();
  return e.ok() ? std::move(*e) : nullptr;
}

void ExpectBf16Close(const EvaluationResult& fp32, const EvaluationResult& bf16, const std::string& what) {
  const double rel = std::abs(bf16.mean.abs_rel - fp32.mean.abs_rel) / fp32.mean.abs_rel;
  EXPECT_LE(rel, 0.01) << what << ": abs_rel fp32 " << fp32.mean.abs_rel << ", bf16 " << bf16.mean.abs_rel;
  EXPECT_LE(std::abs(bf16.mean.a1 - fp32.mean.a1), 0.005) << what << ": a1 fp32 " << fp32.mean.a1 << ", bf16 "
                                                          << bf16.mean.a1;
  // Not the same numbers: bf16 did run (a silent fp32 fallback would pass the bounds).
  EXPECT_NE(bf16.mean.abs_rel, fp32.mean.abs_rel) << what;
}

TEST(PrecisionTest, Bf16IsRefusedWithoutTheInstructionsOrTheFastPath) {
  DepthEstimatorOptions o;
  o.precision = "bf17";
  auto bad = DepthEstimator::Create(kModel, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(), "precision must be fp32, bf16 or auto, got 'bf17'");
  o.precision = "bf16";
  o.fast_path = false;
  auto slow = DepthEstimator::Create(kModel, o);
  ASSERT_FALSE(slow.ok());
  if (CpuHasNativeBf16()) {
    EXPECT_EQ(slow.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(slow.status().message(), "precision bf16 runs on the CPU fast path only (fast_path on, device cpu)");
  } else {
    EXPECT_EQ(slow.status().code(), StatusCode::kFailedPrecondition);
  }
  o.precision = "auto";
  o.fast_path = true;
  auto any = DepthEstimator::Create(kModel, o);
  ASSERT_TRUE(any.ok()) << any.status();
  EXPECT_EQ((*any)->precision(), CpuHasNativeBf16() ? Precision::kBFloat16 : Precision::kFloat32);
}

TEST(PrecisionTest, Bf16KeepsTheErrorsOnTheRealClip) {
  SCAT_REQUIRE_SHARED("data/kitti_raw_clip");
  if (!CpuHasNativeBf16()) GTEST_SKIP() << "this CPU has no native bfloat16 (avx512_bf16 / amx_bf16)";
  const std::string root = testing::SharedDir() + "/data/kitti_raw_clip";
  std::vector<kitti::SplitEntry> entries;
  for (int f = 0; f < 15; ++f) entries.push_back({"2011_09_26/2011_09_26_drive_clip_sync", f, 'l'});
  EvaluationOptions o;
  o.gt = GtSource::kVelodyne;
  auto fp32 = Load("fp32"), bf16 = Load("bf16");
  ASSERT_TRUE(fp32 && bf16);
  auto a = EvaluateDepth(*fp32, root, entries, o);
  auto b = EvaluateDepth(*bf16, root, entries, o);
  ASSERT_TRUE(a.ok() && b.ok()) << a.status() << " " << b.status();
  ExpectBf16Close(*a, *b, "KITTI clip");
  // The fp32 value train-default.sh measured and stored in the shipped file (scat-eval --store).
  auto meta = ReadCheckpointMetadata(kModel);
  ASSERT_TRUE(meta.ok()) << meta.status();
  ASSERT_TRUE(meta->evaluation.contains("clip_eval_velodyne")) << "the shipped default has no stored clip evaluation";
  EXPECT_NEAR(a->mean.abs_rel, meta->evaluation["clip_eval_velodyne"]["abs_rel"].get<double>(), 1e-4);
}

TEST(PrecisionTest, Bf16KeepsTheErrorsOnTinyCityRoadFrames) {
  if (!CpuHasNativeBf16()) GTEST_SKIP() << "this CPU has no native bfloat16 (avx512_bf16 / amx_bf16)";
  testing::TempDir dir;
  const std::string data = dir / "tinycity";
  auto r = testing::Exec(testing::BinDir() + "/scat-synth --output " + data +
                         " --preset road --sequences 3 --frames 6 --width 320 --height 96 --seed 11 --test-fraction 1"
                         " --val-fraction 0 --no-stereo --threads 2");
  ASSERT_EQ(r.code, 0) << r.output;
  auto entries = kitti::ReadSplitFile(data + "/splits/test_files.txt");
  ASSERT_TRUE(entries.ok()) << entries.status();
  ASSERT_GE(entries->size(), 12u);
  EvaluationOptions o;
  o.gt = GtSource::kAnnotated;
  o.eigen.eigen_crop = false;
  auto fp32 = Load("fp32"), bf16 = Load("bf16");
  ASSERT_TRUE(fp32 && bf16);
  auto a = EvaluateDepth(*fp32, data, *entries, o);
  auto b = EvaluateDepth(*bf16, data, *entries, o);
  ASSERT_TRUE(a.ok() && b.ok()) << a.status() << " " << b.status();
  ExpectBf16Close(*a, *b, "TinyCity road");
}

}  // namespace
}  // namespace scat::eval
