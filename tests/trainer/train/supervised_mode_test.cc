// The supervised mode learns depth from exact ground truth: a few steps on a fixed batch
// lower the scale-invariant log loss a lot; the pose network is not touched.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/checkpoint/module_state.h"
#include "trainer/data/dataset.h"
#include "trainer/train/mode.h"

namespace scat::train {
namespace {

TEST(SupervisedModeTest, LossFallsOnAFixedBatchAndPoseIsUntouched) {
  torch::set_num_threads(1);
  torch::manual_seed(0);
  TrainConfig c;
  c.mode = "supervised";
  c.width = 64;
  c.height = 64;
  c.learning_rate = 1e-3;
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

}  // namespace
}  // namespace scat::train
