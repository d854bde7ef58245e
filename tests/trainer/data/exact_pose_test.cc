// Exact poses for pose supervision (TinyCity's poses.txt): the sample list's target → source
// transforms are inv(pose_source) · pose_target (moved to the right camera for a right
// target); the dataset mirrors them with a flip; and with the true depth they explain the
// target through the trainer's own warp, flipped or not, far better than no motion does.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/geometry/warp.h"
#include "core/kitti/layout.h"
#include "core/kitti/poses.h"
#include "core/synth/scene.h"
#include "tests/test_util.h"
#include "tests/trainer/rendered_drive_test.h"
#include "tests/trainer/exact_depth_options.h"
#include "trainer/data/dataset.h"
#include "trainer/data/samples.h"

namespace scat::train {
namespace {

const char* kDrive = "2000_01_01/2000_01_01_drive_0001_sync";
const std::vector<int> kIds = {0, -1, 1, kStereoFrameId};

class ExactPoseTest : public RenderedDriveTest<ExactPoseTest> {
 public:
  static std::string SynthArgs() {
    return "--sequences 1 --frames 5 --width 192 --height 64 --seed 5 --min-speed 1 --max-speed 1.5 --test-fraction 0"
           " --val-fraction 0";
  }
};

// Mean |warped − target| over pixels with depth, warping source `i` (1-based frame slot) with
// the target's true depth and transform T.
double L1(const Sample& s, int i, const torch::Tensor& T) {
  auto depth = s.depth_gt.unsqueeze(0);
  auto K = s.K.unsqueeze(0);
  auto warped = WarpImage(s.frames[i].unsqueeze(0), depth.clamp_min(1e-3), T.unsqueeze(0), K, torch::inverse(K));
  auto err = (warped - s.frames[0].unsqueeze(0)).abs().mean(1, true);
  auto valid = (depth > 0).to(torch::kFloat);
  return ((err * valid).sum() / valid.sum()).item<double>();
}

TEST_F(ExactPoseTest, TransformsAreRelativePosesOfTheSampleCamera) {
  auto list = KittiSamples(Root(), {{kDrive, 2, 'l'}, {kDrive, 2, 'r'}}, kIds);
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->samples.size(), 2u);
  auto poses = kitti::ReadPoses(kitti::PosesPath(Root(), kDrive));
  ASSERT_TRUE(poses.ok()) << poses.status();
  const auto& l = list->samples[0];
  ASSERT_EQ(l.source_transforms.size(), 3u);
  const kitti::Mat34 previous = kitti::Compose(kitti::InverseRigid((*poses)[1]), (*poses)[2]);
  for (int k = 0; k < 12; ++k) EXPECT_NEAR(l.source_transforms[0][k], previous[k], 1e-12) << k;
  // Driving forward: the previous frame's camera sees the target's points farther away.
  EXPECT_GT(previous[11], 0.9);
  EXPECT_LT(l.source_transforms[1][11], -0.9);
  // The stereo entry: the right camera 0.54 m along +x, so points move by −0.54 m.
  EXPECT_NEAR(l.source_transforms[2][3], -synth::kStereoBaselineM, 1e-5);
  // The right camera moves as the left does here (TinyCity keeps roll within a frame's
  // motion tiny): its transform is the left one conjugated by the baseline.
  const auto& r = list->samples[1];
  ASSERT_EQ(r.source_transforms.size(), 3u);
  EXPECT_NEAR(r.source_transforms[2][3], synth::kStereoBaselineM, 1e-5);
  for (int k : {0, 1, 2, 4, 5, 6, 8, 9, 10}) EXPECT_NEAR(r.source_transforms[0][k], previous[k], 1e-12) << k;

  // A drive without poses.txt gives no transforms.
  auto clip = KittiSamples(testing::SharedDir() + "/data/kitti_raw_clip",
                           {{"2011_09_26/2011_09_26_drive_clip_sync", 3, 'l'}}, DefaultFrameIds());
  if (clip.ok()) {
    EXPECT_TRUE(clip->samples[0].source_transforms.empty());
  }
}

TEST_F(ExactPoseTest, DatasetTransformsExplainTheSourcesFlippedOrNot) {
  auto list = KittiSamples(Root(), {{kDrive, 2, 'l'}, {kDrive, 2, 'r'}}, kIds);
  ASSERT_TRUE(list.ok()) << list.status();
  std::vector<torch::Tensor> unflipped;
  for (double flip : {0.0, 1.0}) {
    DatasetOptions o = testing::ExactDepthOptions(192, 64, flip);
    o.load_poses = true;
    MonoDataset ds(*list, o);
    std::vector<Sample> samples;
    for (size_t i = 0; i < 2; ++i) {
      auto s = ds.Get(i, 0);
      ASSERT_TRUE(s.ok()) << s.status();
      ASSERT_EQ(s->source_T.sizes(), (std::vector<int64_t>{3, 4, 4}));
      if (flip == 0) {
        unflipped.push_back(s->source_T);
      } else {
        auto M = torch::diag(torch::tensor({-1.f, 1.f, 1.f, 1.f}));
        EXPECT_TRUE(torch::allclose(s->source_T, torch::matmul(torch::matmul(M, unflipped[i]), M), 1e-6, 1e-7));
      }
      for (int src : {1, 2}) {
        const auto T = s->source_T[src - 1];
        const double exact = L1(*s, src, T), still = L1(*s, src, torch::eye(4)), reversed = L1(*s, src, torch::inverse(T));
        std::printf("flip %.0f sample %zu source %d: L1 exact pose %.4f, no motion %.4f, reversed motion %.4f\n", flip, i,
                    src, exact, still, reversed);
        // At 192x64 the resampling alone leaves about 0.025.
        EXPECT_LT(exact, 0.035);
        EXPECT_LT(exact * 1.6, still);
        EXPECT_LT(exact * 1.6, reversed);
      }
      samples.push_back(*s);
    }
    auto batch = Collate(samples);
    ASSERT_TRUE(batch.ok()) << batch.status();
    EXPECT_EQ(batch->source_T.sizes(), (std::vector<int64_t>{2, 3, 4, 4}));
  }
  // A sample without poses is refused when they are asked for.
  SampleList bare = *list;
  bare.samples[0].source_transforms.clear();
  DatasetOptions o = testing::ExactDepthOptions(192, 64, 0);
  o.load_poses = true;
  auto s = MonoDataset(bare, o).Get(0, 0);
  EXPECT_EQ(s.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.status().message().find("poses.txt"), std::string::npos) << s.status();
}

}  // namespace
}  // namespace scat::train
