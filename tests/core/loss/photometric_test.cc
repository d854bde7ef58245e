// Loss pieces against hand-computed values.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/geometry/intrinsics.h"
#include "core/geometry/pose.h"
#include "core/loss/monodepth_loss.h"
#include "core/loss/photometric.h"

namespace scat::loss {
namespace {

torch::Tensor Noise(int64_t h, int64_t w, uint64_t seed) {
  auto gen = at::detail::createCPUGenerator(seed);
  return torch::rand({1, 3, h, w}, gen, torch::kFloat);
}

// SSIM written the plain way, with avg_pool2d (as the original Monodepth2 computes it).
torch::Tensor PlainSsimError(const torch::Tensor& x_in, const torch::Tensor& y_in) {
  namespace F = torch::nn::functional;
  auto pad = F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReflect);
  auto pool = [](const torch::Tensor& t) { return F::avg_pool2d(t, F::AvgPool2dFuncOptions(3).stride(1)); };
  auto x = F::pad(x_in, pad), y = F::pad(y_in, pad);
  auto mu_x = pool(x), mu_y = pool(y);
  auto sigma_x = pool(x * x) - mu_x * mu_x, sigma_y = pool(y * y) - mu_y * mu_y;
  auto sigma_xy = pool(x * y) - mu_x * mu_y;
  auto n = (2 * mu_x * mu_y + 0.01 * 0.01) * (2 * sigma_xy + 0.03 * 0.03);
  auto d = (mu_x * mu_x + mu_y * mu_y + 0.01 * 0.01) * (sigma_x + sigma_y + 0.03 * 0.03);
  return torch::clamp((1 - n / d) / 2, 0, 1);
}

TEST(SsimErrorTest, SameBitsAndGradientsAsThePlainAvgPoolForm) {
  auto x = Noise(23, 37, 5).repeat({2, 1, 1, 1}).requires_grad_(true);
  auto y = Noise(23, 37, 6).repeat({2, 1, 1, 1}).requires_grad_(true);
  auto plain = PlainSsimError(x, y);
  auto fast = SsimError(x, y);
  EXPECT_EQ((fast - plain).abs().max().item<double>(), 0.0);
  auto w = Noise(23, 37, 7).repeat({2, 1, 1, 1});
  auto g_plain = torch::autograd::grad({(plain * w).sum()}, {x, y});
  auto g_fast = torch::autograd::grad({(fast * w).sum()}, {x, y});
  for (int i = 0; i < 2; ++i) {
    const double scale = g_plain[i].abs().max().item<double>();
    ASSERT_GT(scale, 0);
    EXPECT_LT((g_fast[i] - g_plain[i]).abs().max().item<double>(), 1e-5 * scale) << "input " << i;
  }
}

TEST(PhotometricErrorTest, FusedKernelHasTheSameBitsAndGradientsAsTheTensorForm) {
  // Odd sizes, two images, a patch where prediction and target agree exactly (L1 sign 0 and
  // SSIM error 0 at the clamp's lower end), and a weight other than the default.
  auto x = Noise(23, 37, 8).repeat({2, 1, 1, 1});
  auto y = Noise(23, 37, 9).repeat({2, 1, 1, 1}) * 0.9 + 0.05;
  using torch::indexing::Slice;
  y.index_put_({Slice(), Slice(), Slice(4, 12), Slice(5, 15)}, x.index({Slice(), Slice(), Slice(4, 12), Slice(5, 15)}));
  const PhotometricTarget target(y);
  for (double weight : {kSsimWeight, 0.3}) {
    auto xf = x.clone().requires_grad_(true), xt = x.clone().requires_grad_(true);
    auto fused = PhotometricError(xf, target, weight);
    auto tensors = PhotometricErrorTensors(xt, target, weight);
    ASSERT_EQ(fused.sizes(), (std::vector<int64_t>{2, 1, 23, 37}));
    EXPECT_EQ((fused - tensors).abs().max().item<double>(), 0.0) << "weight " << weight;
    EXPECT_GT(fused.max().item<double>(), 0.05);
    auto w = Noise(23, 37, 10).select(1, 0).unsqueeze(1).repeat({2, 1, 1, 1});
    (fused * w).sum().backward();
    (tensors * w).sum().backward();
    const double scale = xt.grad().abs().max().item<double>();
    ASSERT_GT(scale, 0);
    EXPECT_LT((xf.grad() - xt.grad()).abs().max().item<double>(), 1e-5 * scale) << "weight " << weight;
  }
  // Views (the trainer's frames are slices of the batch) give the same values.
  auto xs = x.transpose(2, 3).contiguous().transpose(2, 3);
  auto batch = torch::stack({y, x}, 1);
  const PhotometricTarget view_target(batch.select(1, 0));
  EXPECT_EQ((PhotometricError(xs, view_target) - PhotometricErrorTensors(x, target)).abs().max().item<double>(), 0.0);
}

TEST(SsimErrorTest, IdenticalImagesHaveZeroError) {
  auto x = Noise(16, 20, 1);
  EXPECT_LT(SsimError(x, x).abs().max().item<double>(), 1e-6);
  EXPECT_LT(PhotometricError(x, x).abs().max().item<double>(), 1e-6);
}

TEST(SsimErrorTest, ConstantImagesFollowTheClosedForm) {
  // Constant images a and b: sigma = 0, SSIM = (2ab + C1) / (a² + b² + C1).
  const double a = 0.2, b = 0.7, c1 = 1e-4;
  // In double: float32 leaves E[x²] − μ² ~1e-8 off zero, which C2 = 9e-4 turns into ~1e-5.
  auto x = torch::full({1, 3, 8, 8}, a, torch::kDouble), y = torch::full({1, 3, 8, 8}, b, torch::kDouble);
  const double ssim = (2 * a * b + c1) / (a * a + b * b + c1);
  const double expected = (1 - ssim) / 2;
  EXPECT_NEAR(SsimError(x, y).mean().item<double>(), expected, 1e-6);
  EXPECT_NEAR(PhotometricError(x, y).mean().item<double>(), 0.85 * expected + 0.15 * 0.5, 1e-6);
}

TEST(PhotometricErrorTest, KnownL1WhenSsimWeightIsZero) {
  auto x = Noise(10, 12, 2);
  auto y = x + 0.125;
  auto e = PhotometricError(x, y, /*ssim_weight=*/0);
  EXPECT_EQ(e.sizes(), (std::vector<int64_t>{1, 1, 10, 12}));
  EXPECT_NEAR(e.min().item<double>(), 0.125, 1e-6);
  EXPECT_NEAR(e.max().item<double>(), 0.125, 1e-6);
}

TEST(SmoothnessTest, ConstantDisparityIsZeroAndAStepIsKnown) {
  auto img = Noise(8, 8, 3);
  EXPECT_EQ(EdgeAwareSmoothness(torch::full({1, 1, 8, 8}, 0.4), img).item<double>(), 0.0);
  // One vertical step of height 1 between columns 3 and 4 on a flat image: |∂x d| is 1 in one
  // of the 7 column pairs, ∂y d is 0, the edge weight is e^0 = 1 → 1/7.
  auto step = torch::zeros({1, 1, 8, 8});
  step.index_put_({torch::indexing::Slice(), torch::indexing::Slice(), torch::indexing::Slice(),
                   torch::indexing::Slice(4)},
                  1.0);
  EXPECT_NEAR(EdgeAwareSmoothness(step, torch::full({1, 3, 8, 8}, 0.5)).item<double>(), 1.0 / 7, 1e-6);
  // An image edge at the same place damps it by e^{-|Δ|}.
  auto edge_img = torch::zeros({1, 3, 8, 8});
  edge_img.index_put_({torch::indexing::Slice(), torch::indexing::Slice(), torch::indexing::Slice(),
                       torch::indexing::Slice(4)},
                      0.5);
  EXPECT_NEAR(EdgeAwareSmoothness(step, edge_img).item<double>(), std::exp(-0.5) / 7, 1e-6);
}

// Loss inputs for a (1, 3, h, w) target and two sources: a small forward motion with a turn,
// the default intrinsics, random disparities at 4 scales, the target's area pyramid.
LossInputs TwoSourceInputs(const torch::Tensor& target, std::vector<torch::Tensor> sources) {
  const int64_t h = target.size(2), w = target.size(3);
  auto K = IntrinsicsMatrix({}, static_cast<int>(w), static_cast<int>(h)).unsqueeze(0);
  LossInputs in;
  in.target = target;
  in.sources = std::move(sources);
  auto aa = torch::tensor({0.0f, 0.02f, 0.0f}).view({1, 1, 3});
  auto t = torch::tensor({0.0f, 0.0f, 0.3f}).view({1, 1, 3});
  in.transforms = {TransformFromParameters(aa, t, true), TransformFromParameters(aa, t, false)};
  in.K = K;
  in.inv_K = torch::inverse(K);
  for (int s = 0; s < 4; ++s) {
    in.disparities.push_back(torch::rand({1, 1, h >> s, w >> s}));
    in.target_pyramid.push_back(torch::nn::functional::interpolate(
        target, torch::nn::functional::InterpolateFuncOptions()
                    .size(std::vector<int64_t>{h >> s, w >> s})
                    .mode(torch::kArea)));
  }
  return in;
}

// A static pair (the source equals the target) with a random depth: the identity error is 0
// everywhere, so auto-masking selects identity at (nearly) every pixel and the minimum is 0.
TEST(MonodepthLossTest, AutomaskPicksIdentityOnAStaticPair) {
  auto target = Noise(32, 64, 4);
  LossInputs in = TwoSourceInputs(target, {target.clone(), target.clone()});
  MonodepthLossOptions opt;
  opt.identity_noise = 0;
  opt.smoothness_weight = 0;
  auto out = MonodepthLoss(in, opt);
  for (const auto& s : out.scales) {
    EXPECT_GT(s.identity_fraction, 0.999);
    EXPECT_LT(s.min_reprojection.item<double>(), 1e-6);
  }
  // Without auto-masking the same pair costs the warping error.
  opt.automask = false;
  EXPECT_GT(MonodepthLoss(in, opt).total.item<double>(), 0.01);
}

// LossShared: a second loss over the same frames that takes the first one's shared part
// (target statistics, identity errors with their noise, rays) gives exactly what computing
// them again gives, and with noise on it reuses the first loss's draw instead of its own.
TEST(MonodepthLossTest, SharedFramePartGivesTheSameLossAndReusesTheNoise) {
  torch::manual_seed(5);
  const LossInputs in = TwoSourceInputs(Noise(32, 64, 4), {Noise(32, 64, 6), Noise(32, 64, 7)});
  MonodepthLossOptions opt;
  opt.identity_noise = 0;
  opt.keep_maps = true;
  const auto first = MonodepthLoss(in, opt);
  ASSERT_TRUE(first.shared);
  ASSERT_TRUE(first.shared->rays.defined());
  LossInputs again = in;  // another branch: other disparities, the same frames
  for (auto& d : again.disparities) d = torch::rand_like(d);
  const auto fresh = MonodepthLoss(again, opt);
  again.shared = first.shared;
  const auto reused = MonodepthLoss(again, opt);
  EXPECT_TRUE(torch::equal(reused.total, fresh.total));
  EXPECT_NE(reused.total.item<double>(), first.total.item<double>());
  EXPECT_TRUE(torch::equal(reused.identity, fresh.identity));
  EXPECT_EQ(reused.shared, first.shared);
  // With tie-break noise: the reusing loss draws none; the same disparities then give the
  // first loss's value exactly.
  opt.identity_noise = 1e-3;
  const auto noisy = MonodepthLoss(in, opt);
  LossInputs same = in;
  same.shared = noisy.shared;
  torch::manual_seed(99);  // a different generator state changes nothing
  EXPECT_TRUE(torch::equal(MonodepthLoss(same, opt).total, noisy.total));
  EXPECT_FALSE(torch::equal(MonodepthLoss(in, opt).total, noisy.total));  // a fresh draw differs
}

}  // namespace
}  // namespace scat::loss
