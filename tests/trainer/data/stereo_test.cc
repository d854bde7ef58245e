// The stereo frame (data.frame_ids "s", Monodepth2's stereo source) on a TinyCity render:
// which file it is, its fixed transform (−baseline for a left target, +baseline for a right
// one, negated by a flip), and that this transform with the true depth explains the target
// through the trainer's own warp, flipped or not, where the opposite sign does not.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/geometry/warp.h"
#include "core/synth/scene.h"
#include "tests/test_util.h"
#include "tests/trainer/rendered_drive_test.h"
#include "tests/trainer/exact_depth_options.h"
#include "trainer/data/dataset.h"
#include "trainer/data/samples.h"
#include "trainer/train/self_supervised.h"

namespace scat::train {
namespace {

const char* kDrive = "2000_01_01/2000_01_01_drive_0001_sync";
const std::vector<int> kStereoIds = {0, -1, 1, kStereoFrameId};

class StereoFrameTest : public RenderedDriveTest<StereoFrameTest> {
 public:
  static std::string SynthArgs() { return "--sequences 1 --frames 4 --width 160 --height 64 --seed 3 --test-fraction 0 --val-fraction 0"; }
};

TEST_F(StereoFrameTest, OtherCameraOfTheSameTimeWithSignedBaseline) {
  auto list = KittiSamples(Root(), {{kDrive, 1, 'l'}, {kDrive, 2, 'r'}}, kStereoIds, 0.25);
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->samples.size(), 2u);
  const auto& l = list->samples[0];
  const auto& r = list->samples[1];
  ASSERT_EQ(l.frames.size(), 4u);
  EXPECT_NE(l.frames[0].find("image_02/data/0000000001.png"), std::string::npos) << l.frames[0];
  EXPECT_NE(l.frames[3].find("image_03/data/0000000001.png"), std::string::npos) << l.frames[3];
  EXPECT_NE(r.frames[3].find("image_02/data/0000000002.png"), std::string::npos) << r.frames[3];
  EXPECT_DOUBLE_EQ(l.stereo_tx, -0.25);
  EXPECT_DOUBLE_EQ(r.stereo_tx, 0.25);
  // The metric baseline from P_rect_02 / P_rect_03 (TinyCity: KITTI's 0.54 m).
  EXPECT_NEAR(l.stereo_baseline_m, synth::kStereoBaselineM, 1e-5);
  EXPECT_NEAR(r.stereo_baseline_m, synth::kStereoBaselineM, 1e-5);
  // Without "s" there is no stereo transform.
  auto mono = KittiSamples(Root(), {{kDrive, 1, 'l'}}, DefaultFrameIds());
  ASSERT_TRUE(mono.ok());
  EXPECT_EQ(mono->samples[0].stereo_tx, 0.0);
  EXPECT_EQ(mono->samples[0].stereo_baseline_m, 0.0);
}

TEST_F(StereoFrameTest, MissingPartnerIsSkippedAndCounted) {
  testing::TempDir mono;
  auto r = testing::Exec(testing::BinDir() + "/scat-synth --output " + (mono / "data") +
                         " --sequences 1 --frames 3 --width 64 --height 32 --seed 3 --no-stereo");
  ASSERT_EQ(r.code, 0) << r.output;
  auto list = KittiSamples(mono / "data", {{kDrive, 1, 'l'}}, kStereoIds);
  ASSERT_TRUE(list.ok()) << list.status();
  EXPECT_EQ(list->samples.size(), 0u);
  EXPECT_EQ(list->skipped_missing_neighbours, 1);
}

TEST_F(StereoFrameTest, VideoFolderRefusesTheStereoFrame) {
  auto list = VideoFolderSamples(Root(), Root() + "/intrinsics.txt", kStereoIds);
  EXPECT_EQ(list.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(list.status().message().find("stereo"), std::string::npos) << list.status();
}

// Mean |warped − target| over pixels with depth, warping the stereo partner with the target's
// true depth in baseline units (metres / 0.54 · baseline) and transform T.
double StereoL1(const Sample& s, const torch::Tensor& T, double baseline) {
  auto depth = s.depth_gt.unsqueeze(0) * (baseline / synth::kStereoBaselineM);
  auto valid = (depth > 0).to(torch::kFloat);
  auto K = s.K.unsqueeze(0);
  auto warped = WarpImage(s.frames[3].unsqueeze(0), depth.clamp_min(1e-3), T.unsqueeze(0), K, torch::inverse(K));
  auto err = (warped - s.frames[0].unsqueeze(0)).abs().mean(1, true);
  return ((err * valid).sum() / valid.sum()).item<double>();
}

TEST_F(StereoFrameTest, TransformExplainsTheTargetFlippedOrNot) {
  const double baseline = 0.1;
  auto list = KittiSamples(Root(), {{kDrive, 1, 'l'}, {kDrive, 2, 'r'}}, kStereoIds, baseline);
  ASSERT_TRUE(list.ok()) << list.status();
  for (double flip : {0.0, 1.0}) {
    MonoDataset ds(*list, testing::ExactDepthOptions(160, 64, flip));
    std::vector<Sample> samples;
    for (size_t i = 0; i < 2; ++i) {
      auto s = ds.Get(i, 0);
      ASSERT_TRUE(s.ok()) << s.status();
      ASSERT_TRUE(s->stereo_T.defined());
      // Left target: the right camera is at +x, so points move by −baseline; a flip mirrors it.
      const double tx = (i == 0 ? -baseline : baseline) * (flip ? -1 : 1);
      EXPECT_NEAR(s->stereo_T[0][3].item<double>(), tx, 1e-7);
      EXPECT_TRUE(torch::equal(s->stereo_T.index({torch::indexing::Slice(0, 3), torch::indexing::Slice(0, 3)}), torch::eye(3)));
      auto opposite = s->stereo_T.clone();
      opposite[0][3] = -tx;
      const double right = StereoL1(*s, s->stereo_T, baseline), wrong = StereoL1(*s, opposite, baseline);
      std::printf("flip %.0f sample %zu: L1 with the stereo transform %.4f, opposite sign %.4f\n", flip, i, right, wrong);
      EXPECT_LT(right, 0.03);
      EXPECT_LT(right * 2, wrong);
      samples.push_back(*s);
    }
    auto batch = Collate(samples);
    ASSERT_TRUE(batch.ok()) << batch.status();
    ASSERT_EQ(batch->stereo_T.sizes(), (std::vector<int64_t>{2, 4, 4}));
    EXPECT_TRUE(torch::equal(batch->stereo_T[1], samples[1].stereo_T));
    // A sample without the stereo frame does not join a batch of samples with it.
    Sample mono = samples[1];
    mono.stereo_T = torch::Tensor();
    auto mixed = Collate({samples[0], mono});
    EXPECT_EQ(mixed.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(mixed.status().message().find("a stereo frame, some not"), std::string::npos) << mixed.status();
  }
}

// The training forward: the stereo source takes the sample's fixed transform (no pose
// network); in the stereo warm-up the depth network's gradient is the stereo term's alone
// (the same as a forward without the temporal sources) and the temporal sources reach only
// the pose network.
TEST_F(StereoFrameTest, ForwardUsesTheFixedTransformAndTheWarmUpKeepsTemporalGradientsFromDepth) {
  auto list = KittiSamples(Root(), {{kDrive, 1, 'l'}, {kDrive, 2, 'l'}}, kStereoIds);
  ASSERT_TRUE(list.ok()) << list.status();
  DatasetOptions o;
  o.width = 160;
  o.height = 64;
  MonoDataset ds(*list, o);
  auto a = ds.Get(0, 0), b = ds.Get(1, 0);
  ASSERT_TRUE(a.ok() && b.ok());
  auto batch = Collate({*a, *b});
  ASSERT_TRUE(batch.ok()) << batch.status();
  torch::manual_seed(0);
  Architecture arch;
  arch.width = 160;
  arch.height = 64;
  DepthNet depth(arch);
  PoseNet pose(18);
  depth->eval();  // batch norm from its running statistics: three forwards see the same network
  pose->eval();
  loss::MonodepthLossOptions lo;
  lo.identity_noise = 0;
  auto grads = [](torch::nn::Module& m) {
    std::vector<torch::Tensor> g;
    for (auto& p : m.parameters()) g.push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
    m.zero_grad();
    return torch::cat([&] {
      std::vector<torch::Tensor> flat;
      for (auto& t : g) flat.push_back(t.flatten());
      return flat;
    }());
  };
  auto all = SelfSupervisedForward(depth, pose, batch->frames_aug, *batch, kStereoIds, lo);
  ASSERT_EQ(all.transforms.size(), 3u);
  EXPECT_TRUE(torch::equal(all.transforms[2], batch->stereo_T));

  auto warm = SelfSupervisedForward(depth, pose, batch->frames_aug, *batch, kStereoIds, lo,
                                    NetworkCompute{}, /*stereo_warmup=*/true);
  ASSERT_EQ(warm.transforms.size(), 3u);
  warm.loss.total.backward();
  const auto depth_warm = grads(*depth), pose_warm = grads(*pose);

  Batch stereo = *batch;  // the target and its stereo partner only
  stereo.frames = batch->frames.index_select(1, torch::tensor({0, 3}));
  stereo.frames_aug = batch->frames_aug.index_select(1, torch::tensor({0, 3}));
  auto only = SelfSupervisedForward(depth, pose, stereo.frames_aug, stereo, {0, kStereoFrameId}, lo);
  only.loss.total.backward();
  const auto depth_only = grads(*depth), pose_only = grads(*pose);

  EXPECT_GT(depth_warm.norm().item<double>(), 0);
  EXPECT_TRUE(torch::allclose(depth_warm, depth_only, 1e-4, 1e-9))
      << (depth_warm - depth_only).abs().max().item<double>() << " of " << depth_only.abs().max().item<double>();
  EXPECT_GT(pose_warm.norm().item<double>(), 0);  // the temporal term trains the pose network
  EXPECT_EQ(pose_only.norm().item<double>(), 0);
  // The warm-up's loss is the stereo term plus the temporal term.
  EXPECT_GT(warm.loss.total.item<double>(), only.loss.total.item<double>());
}

}  // namespace
}  // namespace scat::train
