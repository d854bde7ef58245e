// train.precision=bf16 (mixed precision: the networks under autocast, losses, geometry and
// Adam in float32) against fp32, from the same weights on the same TinyCity batch: the loss
// agrees to bfloat16's precision, Adam's first update points the same way, the weights stay
// float32; the adversarial mode runs in it too; a CPU without native bfloat16 is refused.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/kitti/split.h"
#include "core/model/precision.h"
#include "tests/trainer/tiny_training_set.h"
#include "trainer/data/dataset.h"
#include "trainer/data/samples.h"
#include "trainer/train/mode.h"
#include "trainer/train/self_supervised.h"

namespace scat::train {
namespace {

class MixedPrecisionStepTest : public testing::TinyTrainingSetTest {
 protected:
  static TrainConfig Config(const std::string& mode, const std::string& precision) {
    TrainConfig c;
    c.mode = mode;
    c.width = 64;
    c.height = 64;
    c.batch_size = 2;
    c.seed = 7;
    c.precision = precision;
    return c;
  }

  static Batch MakeBatch() {
    auto entries = kitti::ReadSplitFile(dir_->path() + "/train.txt");
    EXPECT_TRUE(entries.ok()) << entries.status();
    auto samples = KittiSamples(dir_->path() + "/data", *entries, DefaultFrameIds());
    EXPECT_TRUE(samples.ok()) << samples.status();
    DatasetOptions o;
    o.width = 64;
    o.height = 64;
    MonoDataset ds(*samples, o);
    auto a = ds.Get(0, 0), b = ds.Get(7, 0);
    EXPECT_TRUE(a.ok() && b.ok());
    auto batch = Collate({*a, *b});
    EXPECT_TRUE(batch.ok()) << batch.status();
    return *batch;
  }

  struct Run {
    DepthNet depth{nullptr};
    PoseNet pose{nullptr};
    std::unique_ptr<TrainingMode> mode;
  };
  static Run MakeRun(const TrainConfig& c) {
    torch::manual_seed(11);
    Architecture a;
    a.width = c.width;
    a.height = c.height;
    a.kappa = EffectiveKappa(c);
    Run r{DepthNet(a), PoseNet(18), nullptr};
    ModeContext ctx;
    ctx.depth = r.depth;
    ctx.pose = r.pose;
    ctx.config = c;
    ctx.frame_ids = DefaultFrameIds();
    auto mode = MakeTrainingMode(ctx);
    EXPECT_TRUE(mode.ok()) << mode.status();
    if (mode.ok()) r.mode = std::move(*mode);
    return r;
  }

  static torch::Tensor Flat(const Run& r) {
    std::vector<torch::Tensor> parts;
    for (const auto& p : NetworkParameters(r.depth, r.pose)) parts.push_back(p.detach().flatten());
    return torch::cat(parts);
  }

  void SetUp() override {
    torch::set_num_threads(1);
    if (!CpuHasNativeBf16()) {
      auto s = ValidateConfig(Config("baseline", "bf16"));
      EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
      EXPECT_NE(s.message().find("train.precision: precision bf16 needs a CPU with native bfloat16"), std::string::npos)
          << s;
      GTEST_SKIP() << "this CPU has no native bfloat16 (refused as checked above)";
    }
  }
};

TEST_F(MixedPrecisionStepTest, Bf16BaselineStepTracksTheFloat32Step) {
  ASSERT_TRUE(ValidateConfig(Config("baseline", "bf16")).ok());
  Run fp32 = MakeRun(Config("baseline", "fp32")), bf16 = MakeRun(Config("baseline", "bf16"));
  ASSERT_TRUE(fp32.mode && bf16.mode);
  const auto before = Flat(fp32);
  ASSERT_TRUE(torch::equal(before, Flat(bf16)));
  const Batch batch = MakeBatch();
  auto s32 = fp32.mode->Step(batch);
  auto s16 = bf16.mode->Step(batch);
  ASSERT_TRUE(s32.ok()) << s32.status();
  ASSERT_TRUE(s16.ok()) << s16.status();
  ASSERT_TRUE(std::isfinite(s16->loss));
  // The loss before the update: one forward, so bfloat16's 8 significant bits give ~1 %.
  EXPECT_NEAR(s16->loss, s32->loss, 0.02 * s32->loss);
  EXPECT_NE(s16->loss, s32->loss);  // it did run in bfloat16
  for (const auto& p : NetworkParameters(bf16.depth, bf16.pose)) ASSERT_EQ(p.scalar_type(), torch::kFloat);
  // Adam's first update is about lr·sign(gradient) per weight, so it flips wherever a
  // gradient is near zero (measured cosine of the two updates: 0.87); the gradients are
  // compared below.
  const auto d32 = Flat(fp32) - before, d16 = Flat(bf16) - before;
  const double cosine = (d32 * d16).sum().item<double>() / (d32.norm() * d16.norm()).item<double>();
  EXPECT_GT(cosine, 0.75);
  EXPECT_TRUE(torch::isfinite(d16).all().item<bool>());
}

TEST_F(MixedPrecisionStepTest, Bf16GradientsPointWhereTheFloat32GradientsDo) {
  const Batch batch = MakeBatch();
  const auto options = LossOptionsOf(Config("baseline", "fp32"));
  std::vector<torch::Tensor> grads[2];
  double losses[2];
  for (int k = 0; k < 2; ++k) {
    Run r = MakeRun(Config("baseline", k ? "bf16" : "fp32"));
    NetworkCompute compute;
    compute.precision = k ? Precision::kBFloat16 : Precision::kFloat32;
    auto out = SelfSupervisedForward(r.depth, r.pose, batch.frames_aug, batch, DefaultFrameIds(), options, compute);
    for (const auto& d : out.disparities) ASSERT_EQ(d.scalar_type(), torch::kFloat);
    for (const auto& t : out.transforms) ASSERT_EQ(t.scalar_type(), torch::kFloat);
    out.loss.total.backward();
    losses[k] = out.loss.total.item<double>();
    for (const auto& p : NetworkParameters(r.depth, r.pose)) {
      ASSERT_EQ(p.grad().scalar_type(), torch::kFloat);
      grads[k].push_back(p.grad().flatten());
    }
  }
  const auto g32 = torch::cat(grads[0]), g16 = torch::cat(grads[1]);
  const double cosine = (g32 * g16).sum().item<double>() / (g32.norm() * g16.norm()).item<double>();
  // bfloat16 rounds every activation and activation gradient to 8 significant bits: on this
  // untrained network the gradient keeps its direction to a cosine of 0.94 (measured) and its
  // norm; a wrong cast or a float16 path would not.
  EXPECT_GT(cosine, 0.9);
  EXPECT_NEAR(g16.norm().item<double>(), g32.norm().item<double>(), 0.05 * g32.norm().item<double>());
  EXPECT_NEAR(losses[1], losses[0], 0.02 * losses[0]);
  std::printf("bf16 against fp32: loss %.6f / %.6f, gradient cosine %.5f\n", losses[1], losses[0], cosine);
}

TEST_F(MixedPrecisionStepTest, Bf16ScatStepIsFinite) {
  Run bf16 = MakeRun(Config("scat", "bf16"));
  ASSERT_TRUE(bf16.mode);
  const Batch batch = MakeBatch();
  for (int i = 0; i < 2; ++i) {
    auto s = bf16.mode->Step(batch);
    ASSERT_TRUE(s.ok()) << s.status();
    EXPECT_TRUE(std::isfinite(s->loss));
  }
  for (const auto& p : NetworkParameters(bf16.depth, bf16.pose)) ASSERT_EQ(p.scalar_type(), torch::kFloat);
}

TEST(MixedPrecisionConfigTest, UnknownPrecisionIsRefusedWithItsKey) {
  TrainConfig c;
  c.precision = "fp16";
  auto s = ValidateConfig(c);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "train.precision: precision must be fp32, bf16 or auto, got 'fp16'");
  c.precision = "auto";
  EXPECT_TRUE(ValidateConfig(c).ok());
  EXPECT_EQ(NetworkComputeOf(c).precision, CpuHasNativeBf16() ? Precision::kBFloat16 : Precision::kFloat32);
}

// bf16 on a CUDA device is what was asked whatever this CPU has; on the CPU it is checked.
TEST(MixedPrecisionConfigTest, Bf16OnCudaSkipsTheCpuCheckAndBothCallersAgree) {
  TrainConfig c;
  c.precision = "bf16";
  c.device = "cuda:0";
  ASSERT_TRUE(TrainingPrecision(c).ok());
  EXPECT_EQ(*TrainingPrecision(c), Precision::kBFloat16);
  EXPECT_TRUE(ValidateConfig(c).ok());
  EXPECT_EQ(NetworkComputeOf(c).precision, Precision::kBFloat16);
  c.device = "cpu";
  if (CpuHasNativeBf16()) {
    EXPECT_EQ(*TrainingPrecision(c), Precision::kBFloat16);
  } else {
    EXPECT_EQ(TrainingPrecision(c).status().code(), StatusCode::kFailedPrecondition);
    EXPECT_EQ(ValidateConfig(c).code(), StatusCode::kFailedPrecondition);
  }
}

}  // namespace
}  // namespace scat::train
