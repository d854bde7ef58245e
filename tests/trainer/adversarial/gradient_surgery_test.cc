// PCGrad on hand-made vectors, split across several tensors as parameter gradients are.
#include "trainer/adversarial/gradient_surgery.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace scat::adversarial {
namespace {

GradientList Split(std::vector<double> v) {
  // First element in one tensor, the rest in another: sums must run over the whole list.
  auto t = torch::tensor(v, torch::kDouble);
  return {t.slice(0, 0, 1).clone(), t.slice(0, 1).clone()};
}

std::vector<double> Join(const GradientList& g) {
  auto t = torch::cat(g).contiguous();
  return std::vector<double>(t.data_ptr<double>(), t.data_ptr<double>() + t.numel());
}

TEST(PcGradTest, ProjectsAConflictingGradientOntoTheNormalPlane) {
  auto g = Split({1, 0});
  const auto r = Split({-1, 1});
  const auto result = ProjectConflicting(&g, r);
  EXPECT_TRUE(result.projected);
  EXPECT_NEAR(result.cosine, -1.0 / std::sqrt(2.0), 1e-12);
  // g − (g·r/‖r‖²) r = (1, 0) − (−1/2)(−1, 1) = (0.5, 0.5), orthogonal to r.
  const auto v = Join(g);
  EXPECT_NEAR(v[0], 0.5, 1e-12);
  EXPECT_NEAR(v[1], 0.5, 1e-12);
  EXPECT_NEAR(Dot(g, r), 0.0, 1e-12);
}

TEST(PcGradTest, LeavesAgreeingAndOrthogonalGradientsAlone) {
  auto g = Split({2, 1, -1});
  const auto r = Split({1, 1, 1});  // g·r = 2 > 0
  const auto result = ProjectConflicting(&g, r);
  EXPECT_FALSE(result.projected);
  EXPECT_NEAR(result.cosine, 2.0 / (std::sqrt(6.0) * std::sqrt(3.0)), 1e-12);
  EXPECT_EQ(Join(g), (std::vector<double>{2, 1, -1}));
  auto h = Split({1, -1, 0});  // h·r = 0
  EXPECT_FALSE(ProjectConflicting(&h, r).projected);
}

TEST(PcGradTest, ThreeDimensionalExample) {
  auto g = Split({3, -2, 0});
  const auto r = Split({-1, 0, 2});  // g·r = −3, ‖r‖² = 5 → g + 0.6 r = (2.4, −2, 1.2)
  ASSERT_TRUE(ProjectConflicting(&g, r).projected);
  const auto v = Join(g);
  EXPECT_NEAR(v[0], 2.4, 1e-12);
  EXPECT_NEAR(v[1], -2.0, 1e-12);
  EXPECT_NEAR(v[2], 1.2, 1e-12);
}

TEST(CosineTest, ZeroVectorHasCosineZero) {
  EXPECT_EQ(Cosine(Split({0, 0}), Split({1, 2})), 0.0);
  EXPECT_NEAR(Cosine(Split({1, 2}), Split({2, 4})), 1.0, 1e-12);
  EXPECT_NEAR(Cosine(Split({1, 2}), Split({-2, -4})), -1.0, 1e-12);
}

}  // namespace
}  // namespace scat::adversarial
