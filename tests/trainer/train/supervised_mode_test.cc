// The supervised mode learns depth from exact ground truth: a few steps on a fixed batch
// lower the scale-invariant log loss a lot; the pose network is not touched.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/checkpoint/module_state.h"
#include "trainer/data/dataset.h"
#include "trainer/train/mode.h"

namespace scat::train {
namespace {

// Mode supervised at 64x64, Adam 1e-3, one thread, seeded.
TrainConfig SmallConfig() {
  torch::set_num_threads(1);
  torch::manual_seed(0);
  TrainConfig c;
  c.mode = "supervised";
  c.width = 64;
  c.height = 64;
  c.learning_rate = 1e-3;
  return c;
}

TEST(SupervisedModeTest, LossFallsOnAFixedBatchAndPoseIsUntouched) {
  TrainConfig c = SmallConfig();
  Architecture a;
  a.width = 64;
  a.height = 64;
  ModeContext ctx;
  ctx.depth = DepthNet(a);
  ctx.pose = PoseNet(18);
  ctx.config = c;
  ctx.frame_ids = DefaultFrameIds();
  NamedTensors pose_before;
  for (const auto& [n, t] : CollectState(*ctx.pose, "")) pose_before.emplace_back(n, t.clone());
  auto mode = MakeTrainingMode(ctx);
  ASSERT_TRUE(mode.ok()) << mode.status();
  EXPECT_EQ((*mode)->name(), "supervised");

  // A ground plane: depth grows towards the horizon (row 0), the image encodes the row.
  Batch b;
  auto rows = torch::linspace(0, 1, 64).view({1, 1, 64, 1}).expand({2, 1, 64, 64});
  b.depth_gt = (2.0 / (rows * 0.9 + 0.1)).contiguous();  // 2 m at the bottom, 20 m at the top
  auto image = torch::cat({rows, 1 - rows, rows * 0.5}, 1);
  b.frames = torch::stack({image, image, image}, 1);
  b.frames_aug = b.frames;

  Batch missing = b;
  missing.depth_gt = torch::Tensor();
  EXPECT_EQ((*mode)->Step(missing).status().code(), StatusCode::kFailedPrecondition);

  double first = 0, last = 0;
  for (int i = 0; i < 15; ++i) {
    auto stats = (*mode)->Step(b);
    ASSERT_TRUE(stats.ok()) << stats.status();
    if (i == 0) first = stats->loss;
    last = stats->loss;
    EXPECT_TRUE(stats->extra.count("silog_0"));
  }
  EXPECT_LT(last, 0.5 * first) << first << " -> " << last;
  for (const auto& [n, t] : CollectState(*ctx.pose, "")) {
    for (const auto& [m, u] : pose_before) {
      if (n == m) {
        EXPECT_TRUE(torch::equal(t, u)) << n;
      }
    }
  }
}

// loss.pose_weight: the pose network learns the exact transforms of a fixed batch (the pose
// loss falls a lot) while a frozen depth network (train.freeze_depth_steps) stays as it was;
// a batch without exact poses is refused.
TEST(SupervisedModeTest, PoseLossFallsOnAFixedBatchWhileFrozenDepthIsUntouched) {
  TrainConfig c = SmallConfig();
  c.pose_weight = 1.0;
  c.freeze_depth_steps = 1000;
  ASSERT_TRUE(TrainsPoseNetwork(c, DefaultFrameIds()));
  Architecture a;
  a.width = 64;
  a.height = 64;
  ModeContext ctx;
  ctx.depth = DepthNet(a);
  // Monodepth2's pose decoder (x0.01) learns about a millimetre of translation per step here;
  // the gain makes metres reachable.
  c.pose_translation_gain = 100;
  ctx.pose = PoseNet(18, c.pose_translation_gain);
  {
    torch::NoGradGuard no_grad;
    PoseNet plain(18);
    ASSERT_TRUE(LoadState(*plain, CollectState(*ctx.pose, ""), "").ok());
    plain->eval();
    ctx.pose->eval();
    auto x = torch::rand({1, 3, 64, 64}), y = torch::rand({1, 3, 64, 64});
    auto gained = ctx.pose->forward(x, y), monodepth2 = plain->forward(x, y);
    EXPECT_TRUE(torch::allclose(gained.translation, 100 * monodepth2.translation, 1e-4, 1e-7));
    EXPECT_TRUE(torch::equal(gained.axisangle, monodepth2.axisangle));
  }
  ctx.config = c;
  ctx.frame_ids = DefaultFrameIds();
  NamedTensors depth_before;
  for (const auto& [n, t] : CollectState(*ctx.depth, "")) depth_before.emplace_back(n, t.clone());
  auto mode = MakeTrainingMode(ctx);
  ASSERT_TRUE(mode.ok()) << mode.status();

  Batch b;
  b.frames = torch::rand({2, 3, 3, 64, 64});
  b.frames_aug = b.frames;
  auto forward = torch::eye(4).repeat({2, 2, 1, 1});  // (B, S, 4, 4)
  // The previous frame sees the target's points 0.8 m farther, the next one 0.8 m nearer.
  forward.select(1, 0).select(1, 2).select(1, 3).fill_(0.8);
  forward.select(1, 1).select(1, 2).select(1, 3).fill_(-0.8);
  b.source_T = forward;
  Batch missing = b;
  missing.source_T = torch::Tensor();
  EXPECT_EQ((*mode)->Step(missing).status().code(), StatusCode::kFailedPrecondition);

  double first = 0, last = 0;
  for (int i = 0; i < 20; ++i) {
    auto stats = (*mode)->Step(b);
    ASSERT_TRUE(stats.ok()) << stats.status();
    ASSERT_TRUE(stats->extra.count("pose_translation_m"));
    EXPECT_FALSE(stats->extra.count("silog_0"));  // the frozen depth network is not run
    if (i == 0) first = stats->extra["pose_translation_m"];
    last = stats->extra["pose_translation_m"];
  }
  std::printf("pose translation error %.4f m -> %.4f m\n", first, last);
  EXPECT_GT(first, 0.15);  // about 0.8 m / 3 entries from a near-zero start
  EXPECT_LT(last, 0.5 * first);
  for (const auto& [n, t] : CollectState(*ctx.depth, "")) {
    for (const auto& [m, u] : depth_before) {
      if (n == m) {
        EXPECT_TRUE(torch::equal(t, u)) << n;
      }
    }
  }
}

}  // namespace
}  // namespace scat::train
