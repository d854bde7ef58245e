// The exact-pose loss: zero for the exact transform, the mean absolute translation error in
// metres plus the weighted mean absolute rotation-matrix error, and shape checks.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "core/loss/pose_supervision.h"

namespace scat::loss {
namespace {

torch::Tensor Transform(double yaw, double tx, double tz) {
  auto T = torch::eye(4, torch::kDouble);
  T[0][0] = std::cos(yaw);
  T[0][2] = std::sin(yaw);
  T[2][0] = -std::sin(yaw);
  T[2][2] = std::cos(yaw);
  T[0][3] = tx;
  T[2][3] = tz;
  return T.to(torch::kFloat);
}

TEST(PoseSupervisionLossTest, ZeroForTheExactTransformAndMeanAbsoluteErrorsOtherwise) {
  auto exact = torch::stack({Transform(0.01, 0.0, -1.2), Transform(-0.02, 0.1, -0.8)});
  auto same = PoseSupervisionLoss(exact, exact);
  EXPECT_EQ(same.total.item<double>(), 0.0);

  // 0.3 m too far forward on the first sample only: mean over 2 x 3 entries = 0.05 m.
  auto moved = exact.clone();
  moved[0][2][3] = moved[0][2][3] + 0.3;
  auto t = PoseSupervisionLoss(moved, exact);
  EXPECT_NEAR(t.translation.item<double>(), 0.05, 1e-6);
  EXPECT_NEAR(t.rotation.item<double>(), 0.0, 1e-7);
  EXPECT_NEAR(t.total.item<double>(), 0.05, 1e-6);

  // A yaw error of 0.1 rad on both: four rotation entries change by ~sin/cos differences.
  auto turned = torch::stack({Transform(0.11, 0.0, -1.2), Transform(0.08, 0.1, -0.8)});
  auto r = PoseSupervisionLoss(turned, exact, /*rotation_weight=*/10.0);
  const double expected_rotation =
      (2 * (std::abs(std::cos(0.11) - std::cos(0.01)) + std::abs(std::sin(0.11) - std::sin(0.01))) +
       2 * (std::abs(std::cos(0.08) - std::cos(-0.02)) + std::abs(std::sin(0.08) - std::sin(-0.02)))) /
      18.0;
  EXPECT_NEAR(r.rotation.item<double>(), expected_rotation, 1e-6);
  EXPECT_NEAR(r.total.item<double>(), r.translation.item<double>() + 10.0 * expected_rotation, 1e-5);
  auto unweighted = PoseSupervisionLoss(turned, exact, 0.0);
  EXPECT_NEAR(unweighted.total.item<double>(), unweighted.translation.item<double>(), 1e-7);
}

TEST(PoseSupervisionLossTest, GradientPointsTowardsTheExactTranslation) {
  auto exact = Transform(0.0, 0.0, -1.0).unsqueeze(0);
  auto pred = exact.clone();
  pred[0][2][3] = -0.5;  // 0.5 m short
  pred.requires_grad_(true);
  PoseSupervisionLoss(pred, exact).total.backward();
  EXPECT_GT(pred.grad()[0][2][3].item<double>(), 0);  // lowering t_z (towards −1) lowers the loss
}

TEST(PoseSupervisionLossTest, ShapesAreChecked) {
  auto a = torch::eye(4).unsqueeze(0);
  EXPECT_THROW(PoseSupervisionLoss(a, torch::eye(4).repeat({2, 1, 1})), c10::Error);
  EXPECT_THROW(PoseSupervisionLoss(torch::eye(3).unsqueeze(0), torch::eye(3).unsqueeze(0)), c10::Error);
}

}  // namespace
}  // namespace scat::loss
