#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "core/geometry/intrinsics.h"
#include "core/geometry/pose.h"
#include "core/geometry/warp.h"
#include "tests/test_util.h"

namespace scat {
namespace {

TEST(PoseTest, RotationAboutZMatchesAnalytic) {
  const double th = 0.3;
  auto R = RotationFromAxisAngle(torch::tensor({0.0f, 0.0f, static_cast<float>(th)}).view({1, 1, 3}));
  ASSERT_EQ(R.sizes(), (std::vector<int64_t>{1, 4, 4}));
  auto r = R[0];
  EXPECT_NEAR(r[0][0].item<float>(), std::cos(th), 1e-6);
  EXPECT_NEAR(r[0][1].item<float>(), -std::sin(th), 1e-6);
  EXPECT_NEAR(r[1][0].item<float>(), std::sin(th), 1e-6);
  EXPECT_NEAR(r[1][1].item<float>(), std::cos(th), 1e-6);
  EXPECT_NEAR(r[2][2].item<float>(), 1.0, 1e-6);
  EXPECT_NEAR(r[3][3].item<float>(), 1.0, 1e-6);
  EXPECT_NEAR(r[0][2].item<float>(), 0.0, 1e-6);
}

TEST(PoseTest, RotationIsOrthonormalAndZeroIsIdentity) {
  torch::manual_seed(0);
  auto R = RotationFromAxisAngle(torch::randn({5, 1, 3}) * 0.5).slice(1, 0, 3).slice(2, 0, 3);
  auto I = torch::eye(3).expand({5, 3, 3});
  EXPECT_LT((torch::matmul(R, R.transpose(1, 2)) - I).abs().max().item<float>(), 1e-5);
  auto R0 = RotationFromAxisAngle(torch::zeros({1, 3}));
  EXPECT_TRUE(torch::allclose(R0[0], torch::eye(4)));
}

TEST(PoseTest, InversionRuleGivesTheInverseTransform) {
  torch::manual_seed(1);
  auto aa = torch::randn({3, 1, 3}) * 0.2, t = torch::randn({3, 1, 3});
  auto M = TransformFromParameters(aa, t, false);
  auto Minv = TransformFromParameters(aa, t, true);
  auto I = torch::eye(4).expand({3, 4, 4});
  EXPECT_LT((torch::matmul(M, Minv) - I).abs().max().item<float>(), 1e-5);
  // M = T·R: the translation column is t itself.
  EXPECT_TRUE(torch::allclose(M.slice(1, 0, 3).select(2, 3), t.squeeze(1)));
}

TEST(IntrinsicsTest, KittiDefaultsAndScaling) {
  auto K = IntrinsicsMatrix({}, 640, 192);
  EXPECT_FLOAT_EQ(K[0][0].item<float>(), 0.58f * 640);
  EXPECT_FLOAT_EQ(K[1][1].item<float>(), 1.92f * 192);
  EXPECT_FLOAT_EQ(K[1][2].item<float>(), 96.f);
  auto K2 = ScaleIntrinsics(K, 2);
  EXPECT_FLOAT_EQ(K2[0][0].item<float>(), 0.58f * 160);
  EXPECT_FLOAT_EQ(K2[2][2].item<float>(), 1.f);
}

TEST(WarpTest, IdentityPoseReproducesTheSource) {
  torch::manual_seed(2);
  const int H = 24, W = 40;
  auto K = IntrinsicsMatrix({}, W, H);
  auto invK = torch::inverse(K);
  auto depth = torch::rand({2, 1, H, W}) * 10 + 1;
  auto src = torch::rand({2, 3, H, W});
  auto T = torch::eye(4).expand({2, 4, 4});
  auto warped = WarpImage(src, depth, T, K, invK);
  EXPECT_LT((warped - src).abs().max().item<float>(), 1e-4);
}

TEST(WarpTest, LateralTranslationShiftsByDisparity) {
  // A fronto-parallel plane at depth Z, camera moved by b along x: pixels shift by fx·b/Z.
  const int H = 16, W = 64;
  auto K = IntrinsicsMatrix({}, W, H);
  const float fx = K[0][0].item<float>();
  const float Z = 5.f, b = 5.f * 4.f / fx;  // a 4-pixel shift
  auto depth = torch::full({1, 1, H, W}, Z);
  auto T = torch::eye(4).unsqueeze(0).clone();
  T[0][0][3] = b;
  auto pts = BackprojectDepth(depth, torch::inverse(K));
  auto grid = Project3D(pts, K, T, H, W);
  // Normalised x of pixel u is 2u/(W-1) - 1; projected u' = u + 4.
  float gx = grid[0][5][10][0].item<float>();
  EXPECT_NEAR((gx + 1) / 2 * (W - 1), 14.f, 1e-3);
  float gy = grid[0][5][10][1].item<float>();
  EXPECT_NEAR((gy + 1) / 2 * (H - 1), 5.f, 1e-3);
}

TEST(WarpTest, GradientsReachDepthAndPose) {
  const int H = 12, W = 20;
  auto K = IntrinsicsMatrix({}, W, H);
  auto depth = (torch::rand({1, 1, H, W}) * 5 + 2).requires_grad_(true);
  auto aa = (torch::randn({1, 1, 3}) * 0.01).requires_grad_(true);
  auto t = (torch::randn({1, 1, 3}) * 0.1).requires_grad_(true);
  auto src = torch::rand({1, 3, H, W});
  auto warped = WarpImage(src, depth, TransformFromParameters(aa, t, false), K, torch::inverse(K));
  warped.sum().backward();
  EXPECT_GT(depth.grad().abs().sum().item<float>(), 0.f);
  EXPECT_GT(t.grad().abs().sum().item<float>(), 0.f);
  EXPECT_GT(aa.grad().abs().sum().item<float>(), 0.f);
}

TEST(WarpTest, FusedProjectionHasTheSameGridBitsAndGradientsAsTheTensorForm) {
  const int H = 13, W = 21, B = 2;
  torch::manual_seed(3);
  auto K = IntrinsicsMatrix({}, W, H).unsqueeze(0).expand({B, 4, 4}).contiguous();
  auto depth = torch::rand({B, 1, H, W}) * 5 + 2;
  auto aa = torch::randn({B, 1, 3}) * 0.05;
  auto t = torch::randn({B, 1, 3}) * 0.2;
  auto run = [&](bool fused) {
    auto d = depth.clone().requires_grad_(true);
    auto a = aa.clone().requires_grad_(true), tr = t.clone().requires_grad_(true);
    auto points = BackprojectDepth(d, torch::inverse(K));
    auto T = TransformFromParameters(a, tr, false);
    auto grid = fused ? Project3D(points, K, T, H, W) : Project3DTensors(points, K, T, H, W);
    auto w = torch::linspace(-1, 1, grid.numel()).view(grid.sizes());
    (grid * w).sum().backward();
    return std::vector<torch::Tensor>{grid.detach(), d.grad(), a.grad(), tr.grad()};
  };
  auto fused = run(true), tensors = run(false);
  ASSERT_EQ(fused[0].sizes(), (std::vector<int64_t>{B, H, W, 2}));
  EXPECT_EQ((fused[0] - tensors[0]).abs().max().item<double>(), 0.0);
  for (int i = 1; i < 4; ++i) {
    const double scale = tensors[i].abs().max().item<double>();
    ASSERT_GT(scale, 0) << i;
    EXPECT_LT((fused[i] - tensors[i]).abs().max().item<double>(), 1e-4 * scale) << "gradient " << i;
  }
}

}  // namespace
}  // namespace scat
