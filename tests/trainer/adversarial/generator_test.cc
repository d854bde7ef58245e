// NoiseGenerator, its history buffer and the gradient-cosine histogram.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <opencv2/imgcodecs.hpp>

#include "core/checkpoint/module_state.h"
#include "tests/test_util.h"
#include "trainer/adversarial/cosine_histogram.h"
#include "trainer/adversarial/generator_history.h"
#include "trainer/adversarial/noise_generator.h"

namespace scat::adversarial {
namespace {

TEST(NoiseGeneratorTest, StartsNearTheIdentityOnZ) {
  torch::manual_seed(0);
  NoiseGenerator g;
  const auto z = torch::randn({2, 3, 16, 16});
  const auto d = g->forward(z);
  EXPECT_EQ(d.sizes(), z.sizes());
  // Weights N(0, 0.01): the residual branch is tiny next to z.
  EXPECT_LT((d - z).abs().max().item<double>(), 0.01);
  EXPECT_GT((d - z).abs().max().item<double>(), 0.0);
  EXPECT_EQ(g->parameters().size(), 8u);  // four 1x1 convolutions, weights and biases
  int64_t count = 0;
  for (auto& p : g->parameters()) count += p.numel();
  EXPECT_EQ(count, (3 * 20 + 20) + 2 * (20 * 20 + 20) + (20 * 3 + 3));
}

// ApplyGenerator runs the 1x1 convolutions channels-last: the same δ (NCHW-contiguous) and the
// same gradients (to rounding) as torch::conv2d on NCHW tensors with those weights.
TEST(NoiseGeneratorTest, ChannelsLastGivesTheNchwResult) {
  torch::manual_seed(2);
  NoiseGeneratorOptions o;
  o.init_std = 0.3;  // far from the identity, so every layer matters
  for (bool conditioned : {false, true}) {
    o.image_conditioned = conditioned;
    NoiseGenerator g(o);
    const auto z = torch::randn({3, 3, 12, 20}).requires_grad_(true);
    const auto x = torch::rand({3, 3, 12, 20});
    const auto params = g->parameters();
    const auto fast = ApplyGenerator(params, conditioned, z, x);
    torch::Tensor h = conditioned ? torch::cat({z, x}, 1) : z;
    for (size_t i = 0; i < 4; ++i) {
      h = torch::conv2d(h, params[2 * i], params[2 * i + 1]);
      if (i < 3) h = torch::relu(h);
    }
    const auto reference = z + h;
    ASSERT_EQ(fast.sizes(), reference.sizes());
    EXPECT_TRUE(fast.is_contiguous());
    EXPECT_LT((fast - reference).abs().max().item<double>(), 1e-5);
    EXPECT_GT((reference - z).abs().max().item<double>(), 0.1);
    const auto w = torch::randn_like(reference);
    auto inputs = params;
    inputs.push_back(z);
    const auto g_fast = torch::autograd::grad({(fast * w).sum()}, inputs);
    const auto g_ref = torch::autograd::grad({(reference * w).sum()}, inputs);
    for (size_t i = 0; i < inputs.size(); ++i) {
      const double scale = g_ref[i].abs().max().item<double>();
      EXPECT_LT((g_fast[i] - g_ref[i]).abs().max().item<double>(), 1e-4 * scale + 1e-6) << "input " << i;
    }
  }
}

TEST(NoiseGeneratorTest, ImageConditionedSeesTheImage) {
  NoiseGeneratorOptions o;
  o.image_conditioned = true;
  o.init_std = 0.5;
  torch::manual_seed(0);
  NoiseGenerator g(o);
  const auto z = torch::randn({1, 3, 8, 8});
  const auto a = g->forward(z, torch::zeros({1, 3, 8, 8}));
  const auto b = g->forward(z, torch::ones({1, 3, 8, 8}));
  EXPECT_GT((a - b).abs().max().item<double>(), 1e-3);
}

TEST(GeneratorHistoryTest, KeepsTheNewestSnapshotsAndRoundTrips) {
  torch::manual_seed(4);
  NoiseGenerator g;
  GeneratorHistory h(3);
  std::vector<float> first_weights;
  for (int i = 0; i < 5; ++i) {
    {
      torch::NoGradGuard no_grad;
      g->parameters()[0].fill_(static_cast<float>(i));
    }
    h.Push(g);
  }
  ASSERT_EQ(h.size(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(h.at(k)[0].flatten()[0].item<float>(), 2.0f + k);
  EXPECT_FALSE(h.at(0)[0].requires_grad());
  // Snapshots are copies: changing the generator leaves them alone.
  {
    torch::NoGradGuard no_grad;
    g->parameters()[0].fill_(9);
  }
  EXPECT_FLOAT_EQ(h.at(2)[0].flatten()[0].item<float>(), 4.0f);
  // A snapshot computes what the generator computed when it was pushed.
  const auto z = torch::randn({1, 3, 4, 4});
  {
    torch::NoGradGuard no_grad;
    g->parameters()[0].fill_(4);
  }
  EXPECT_TRUE(torch::allclose(h.Apply(2, g, z, {}), g->forward(z).detach()));

  const auto picks = h.Sample(2);
  ASSERT_EQ(picks.size(), 2u);
  EXPECT_NE(picks[0], picks[1]);
  EXPECT_EQ(h.Sample(10).size(), 3u);

  NamedTensors state;
  h.Collect("h.", g, &state);
  GeneratorHistory back(3);
  ASSERT_TRUE(back.Load("h.", state, g).ok());
  ASSERT_EQ(back.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    for (size_t i = 0; i < 8; ++i) EXPECT_TRUE(torch::equal(back.at(k)[i], h.at(k)[i]));
  }
  NamedTensors broken = state;
  broken.pop_back();
  EXPECT_EQ(back.Load("h.", broken, g).code(), StatusCode::kFailedPrecondition);
}

TEST(CosineHistogramTest, BinsCountsAndState) {
  CosineHistogram h;
  for (double c : {-1.0, -0.51, -0.01, 0.0, 0.3, 0.99, 1.0, 1.5}) h.Add(c);
  EXPECT_EQ(h.total(), 8);
  EXPECT_EQ(h.counts()[0].item<int64_t>(), 1);   // -1.0
  EXPECT_EQ(h.counts()[9].item<int64_t>(), 1);   // -0.51 → [-0.55, -0.5)
  EXPECT_EQ(h.counts()[19].item<int64_t>(), 1);  // -0.01
  EXPECT_EQ(h.counts()[20].item<int64_t>(), 1);  // 0.0
  EXPECT_EQ(h.counts()[39].item<int64_t>(), 3);  // 0.99, 1.0, 1.5 clamped
  EXPECT_NEAR(h.fraction_negative(), 3.0 / 8.0, 1e-12);
  EXPECT_NEAR(h.mean(), (-1 - 0.51 - 0.01 + 0 + 0.3 + 0.99 + 1 + 1) / 8.0, 1e-12);
  CosineHistogram back;
  ASSERT_TRUE(back.Load(h.State()).ok());
  EXPECT_TRUE(torch::equal(back.counts(), h.counts()));
  EXPECT_DOUBLE_EQ(back.mean(), h.mean());
  EXPECT_EQ(back.Load(torch::zeros({5})).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(h.ToJson()["counts"].size(), 40u);

  testing::TempDir dir;
  const std::string png = dir / "cos.png";
  ASSERT_TRUE(h.WritePng(png, "test").ok());
  const cv::Mat img = cv::imread(png);
  EXPECT_EQ(img.cols, 800);
  EXPECT_EQ(img.rows, 420);
  EXPECT_EQ(CosineHistogram().WritePng(png, "empty").code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace scat::adversarial
