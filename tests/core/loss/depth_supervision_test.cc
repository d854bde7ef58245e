// The scale-invariant log loss on hand-made depths.
#include "core/loss/depth_supervision.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

namespace scat::loss {
namespace {

TEST(ScaleInvariantLogLossTest, ZeroForTheTruthAndForAScaledTruthWhenLambdaIsOne) {
  const auto gt = torch::rand({2, 1, 8, 8}) * 50 + 1;
  EXPECT_NEAR(ScaleInvariantLogLoss(gt, gt).item<double>(), 0.0, 1e-7);
  // pred = 2·gt: d = log 2 everywhere → mean(d²) − λ·mean(d)² = (1 − λ)·log²2.
  const double l2 = std::log(2.0) * std::log(2.0);
  EXPECT_NEAR(ScaleInvariantLogLoss(gt * 2, gt, 0.85).item<double>(), 0.15 * l2, 1e-5);
  EXPECT_NEAR(ScaleInvariantLogLoss(gt * 2, gt, 1.0).item<double>(), 0.0, 1e-6);
  EXPECT_NEAR(ScaleInvariantLogLoss(gt * 2, gt, 0.0).item<double>(), l2, 1e-5);
}

TEST(ScaleInvariantLogLossTest, HandComputedValueAndInvalidPixelsIgnored) {
  // Two valid pixels: d = log 2 and log 0.5 = −log 2 → mean 0, mean(d²) = log²2.
  auto gt = torch::tensor({10.0f, 10.0f, 0.0f, 0.0f}).reshape({1, 1, 2, 2});
  auto pred = torch::tensor({20.0f, 5.0f, 1000.0f, 0.001f}).reshape({1, 1, 2, 2});
  EXPECT_NEAR(ScaleInvariantLogLoss(pred, gt, 0.85).item<double>(), std::log(2.0) * std::log(2.0), 1e-5);
  // No valid pixel: 0, and backward still runs.
  auto p = torch::ones({1, 1, 2, 2}, torch::requires_grad());
  auto l = ScaleInvariantLogLoss(p, torch::zeros({1, 1, 2, 2}));
  EXPECT_EQ(l.item<double>(), 0.0);
  l.backward();
  EXPECT_TRUE(p.grad().defined());
}

}  // namespace
}  // namespace scat::loss
