// ProjectPerturbation: the exact per-sample L2 projection of REFERENCE §1.
#include "trainer/adversarial/perturbation.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace scat::adversarial {
namespace {

torch::Tensor Norms(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).reshape({a.size(0), -1}).to(torch::kDouble).norm(2, 1);
}

TEST(EpsilonTest, ScalesWithTheSquareRootOfThePixelCount) {
  EXPECT_DOUBLE_EQ(EpsilonAt(135, 640, 192), 135.0);
  EXPECT_DOUBLE_EQ(EpsilonAt(135, 320, 96), 67.5);
  EXPECT_NEAR(EpsilonAt(135, 64, 64), 135.0 * std::sqrt(4096.0 / 122880.0), 1e-12);
}

TEST(ProjectionTest, NormEqualsEpsilonWhenReachable) {
  torch::manual_seed(1);
  const auto x = torch::rand({6, 3, 32, 48});
  const auto d = torch::randn({6, 3, 32, 48});
  for (double eps : {0.5, 5.0, 20.0, 35.0}) {  // full saturation here is about 39
    auto p = ProjectPerturbation(x, d, eps);
    ASSERT_TRUE(p.reachable.all().item<bool>()) << eps;
    const auto n = Norms(p.images, x);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(n[i].item<double>() / eps, 1.0, 1e-4) << "eps " << eps << " sample " << i;
    EXPECT_GE(p.images.min().item<float>(), 0.0f);
    EXPECT_LE(p.images.max().item<float>(), 1.0f);
  }
}

TEST(ProjectionTest, LargeEpsilonClipsManyPixelsAndStillHitsTheNorm) {
  // RMS 0.222 (the paper's ε at any size): a good share of the pixels saturate.
  torch::manual_seed(2);
  const auto x = torch::rand({2, 3, 96, 320});
  const auto d = torch::randn({2, 3, 96, 320});
  const double eps = EpsilonAt(135, 320, 96);
  auto p = ProjectPerturbation(x, d, eps);
  ASSERT_TRUE(p.reachable.all().item<bool>());
  const auto n = Norms(p.images, x);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(n[i].item<double>() / eps, 1.0, 1e-4);
  const double saturated = ((p.images == 0) | (p.images == 1)).to(torch::kDouble).mean().item<double>();
  EXPECT_GT(saturated, 0.01) << "expected clipping at this epsilon";
}

// The growing passes and the sort find the same η (the one where f(η) = Σ min(η²δᵢ², cᵢ) = ε²
// in double precision), at small and large ε, on images with saturated regions (sky at 1,
// shadows at 0, where an element saturates at once).
TEST(ProjectionTest, GrowingPassesAndSortFindTheSameExactEta) {
  torch::manual_seed(6);
  auto x = torch::rand({4, 3, 48, 160});
  x.slice(2, 0, 10).fill_(1.0);   // a saturated sky
  x.slice(2, 40, 48).fill_(0.0);  // black shadows
  const auto d = torch::randn({4, 3, 48, 160});
  for (double eps : {0.3, EpsilonAt(135, 160, 48), 60.0}) {
    const auto fast = ProjectPerturbation(x, d, eps);
    const auto sorted = ProjectPerturbation(x, d, eps, /*max_passes=*/0);
    ASSERT_TRUE(fast.reachable.all().item<bool>()) << eps;
    ASSERT_TRUE(torch::equal(fast.reachable, sorted.reachable));
    const auto xd = x.reshape({4, -1}).to(torch::kDouble), dd = d.reshape({4, -1}).to(torch::kDouble);
    const auto room = torch::where(dd > 0, 1.0 - xd, torch::where(dd < 0, xd, torch::zeros_like(xd)));
    for (int i = 0; i < 4; ++i) {
      const double a = fast.eta[i].item<double>(), b = sorted.eta[i].item<double>();
      EXPECT_NEAR(a / b, 1.0, 1e-12) << "eps " << eps << " sample " << i;
      const double f = torch::minimum(a * a * dd[i].square(), room[i].square()).sum().item<double>();
      EXPECT_NEAR(f / (eps * eps), 1.0, 1e-12) << "eps " << eps << " sample " << i;
    }
  }
}

TEST(ProjectionTest, SaturatesWhenEpsilonIsOutOfReach) {
  // x0 = 0.5 everywhere: the farthest any element can move is 0.5, so the largest norm is
  // 0.5·sqrt(n) = 0.5·sqrt(48) ≈ 3.46.
  const auto x = torch::full({1, 3, 4, 4}, 0.5);
  torch::manual_seed(3);
  auto d = torch::randn({1, 3, 4, 4});
  d[0][0][0][0] = 0;  // an element that does not move stays at x0
  auto p = ProjectPerturbation(x, d, 10.0);
  EXPECT_FALSE(p.reachable.item<bool>());
  EXPECT_TRUE(torch::equal(p.images.gt(0.5), d.gt(0)));
  EXPECT_FLOAT_EQ(p.images[0][0][0][0].item<float>(), 0.5f);
  const auto moved = p.images.reshape({-1}).slice(0, 1);
  EXPECT_TRUE(((moved == 0) | (moved == 1)).all().item<bool>());
  EXPECT_NEAR(Norms(p.images, x)[0].item<double>(), 0.5 * std::sqrt(47.0), 1e-6);
}

TEST(ProjectionTest, HandWorkedPiecewiseCase) {
  // x0 = (0.9, 0.5), δ = (1, 1): element 0 saturates at η = 0.1 (its share is 0.01); past
  // that the norm² is 0.01 + η², so ε = 0.3 needs η² = 0.08.
  const auto x = torch::tensor({0.9f, 0.5f}).reshape({1, 2});
  const auto d = torch::tensor({1.0f, 1.0f}).reshape({1, 2});
  auto p = ProjectPerturbation(x, d, 0.3);
  EXPECT_NEAR(p.eta.item<double>(), std::sqrt(0.08), 1e-7);  // x0 is float32
  EXPECT_FLOAT_EQ(p.images[0][0].item<float>(), 1.0f);
  EXPECT_NEAR(p.images[0][1].item<float>(), 0.5 + std::sqrt(0.08), 1e-6);
}

TEST(ProjectionTest, ZeroEpsilonReturnsTheImage) {
  const auto x = torch::rand({2, 3, 8, 8});
  auto p = ProjectPerturbation(x, torch::randn({2, 3, 8, 8}), 0.0);
  EXPECT_TRUE(torch::allclose(p.images, x));
}

TEST(ProjectionTest, GradientFlowsToDelta) {
  const auto x = torch::rand({1, 3, 8, 8});
  auto d = torch::randn({1, 3, 8, 8}, torch::requires_grad());
  auto p = ProjectPerturbation(x, d, 1.0);
  p.images.sum().backward();
  ASSERT_TRUE(d.grad().defined());
  EXPECT_GT(d.grad().abs().sum().item<double>(), 0.0);
}

}  // namespace
}  // namespace scat::adversarial
