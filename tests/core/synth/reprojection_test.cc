// The signal the trainer learns from: warping frame t+1 into frame t with the true depth
// and the true pose (core/geometry's WarpImage, as the trainer does) must explain frame t
// far better than with a wrong depth or a wrong pose.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/geometry/intrinsics.h"
#include "core/geometry/warp.h"
#include "core/kitti/poses.h"
#include "core/synth/renderer.h"

namespace scat::synth {
namespace {

torch::Tensor ImageTensor(const cv::Mat& bgr) {
  auto t = torch::from_blob(bgr.data, {bgr.rows, bgr.cols, 3}, torch::kUInt8).to(torch::kFloat32) / 255.0;
  return t.permute({2, 0, 1}).flip(0).unsqueeze(0).contiguous();  // RGB, (1, 3, H, W)
}
torch::Tensor DepthTensor(const cv::Mat& d) {
  return torch::from_blob(d.data, {1, 1, d.rows, d.cols}, torch::kFloat32).clone();
}
torch::Tensor PoseTensor(const kitti::Mat34& m) {
  auto t = torch::eye(4, torch::kFloat64);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) t[r][c] = m[r * 4 + c];
  return t.to(torch::kFloat32).unsqueeze(0);
}

struct Pair {
  torch::Tensor target, source, depth, T, K, inv_K, valid;
};

Pair MakePair(uint64_t seed, int frame, SceneOptions o = {}) {
  o.width = 640;
  o.height = 192;
  o.min_speed = 1.0f;  // a baseline that makes depth observable (the slowest drives move 0.3 m)
  o.frames = frame + 2;
  o.lookahead_m = 150;
  auto s = GenerateScene(o, seed);
  EXPECT_TRUE(s.ok());
  const Renderer r(&*s);
  const RenderedFrame a = r.Render(frame), b = r.Render(frame + 1);
  const auto poses = TrajectoryPoses(*s);
  Pair p;
  p.target = ImageTensor(a.bgr);
  p.source = ImageTensor(b.bgr);
  p.depth = DepthTensor(a.depth);
  // Target camera -> source camera: inverse(pose_source) · pose_target.
  p.T = PoseTensor(kitti::Compose(kitti::InverseRigid(poses[frame + 1]), poses[frame]));
  NormalizedIntrinsics n;
  p.K = IntrinsicsMatrix(n, o.width, o.height).unsqueeze(0);
  p.inv_K = torch::inverse(p.K);
  // Pixels with depth (not sky) that land inside the source image.
  auto grid = Project3D(BackprojectDepth(p.depth, p.inv_K), p.K, p.T, o.height, o.width);
  auto inside = (grid.abs() <= 1).all(-1).unsqueeze(1);
  p.valid = (p.depth > 0).logical_and(inside).to(torch::kFloat32);
  return p;
}

double L1(const Pair& p, const torch::Tensor& depth, const torch::Tensor& T, bool smooth = false) {
  auto warped = WarpImage(p.source, depth, T, p.K, p.inv_K);
  auto err = (warped - p.target).abs().mean(1, true);
  if (smooth) err = torch::avg_pool2d(err, 3, 1, 1);
  return ((err * p.valid).sum() / p.valid.sum()).item<double>();
}

TEST(ReprojectionTest, TrueDepthAndPoseExplainTheNextFrame) {
  for (uint64_t seed : {1u, 2u}) {
    const Pair p = MakePair(seed, 4);
    ASSERT_GT(p.valid.mean().item<double>(), 0.4);
    const double truth = L1(p, p.depth, p.T);
    const double half = L1(p, p.depth * 0.5, p.T);
    const double dbl = L1(p, p.depth * 2.0, p.T);
    const double flat = L1(p, torch::full_like(p.depth, 10.0), p.T);
    const double still = L1(p, p.depth, torch::eye(4).unsqueeze(0));
    std::printf("seed %llu: L1 true %.4f | depth x0.5 %.4f, x2 %.4f, 10 m %.4f | identity pose %.4f\n",
                static_cast<unsigned long long>(seed), truth, half, dbl, flat, still);
    EXPECT_LT(truth, 0.02);
    for (double wrong : {half, dbl, flat, still}) EXPECT_LT(truth * 2.5, wrong);
  }
}

// The road preset's static parts (multi-lane roads, open roadsides, overpasses, a pitched
// and rolled camera of varied height, its pitch moving from frame to frame): poses and
// depth stay exact. Moving traffic is left out here, since it breaks the static-world
// assumption on purpose, and so is the per-frame sensor noise of the randomised appearance.
TEST(ReprojectionTest, RoadPresetWithoutTrafficKeepsPosesAndDepthExact) {
  SceneOptions o = RoadPreset(SceneOptions{});
  o.traffic = 0;
  o.randomize_appearance = false;
  int pitched = 0;
  for (uint64_t seed : {3u, 4u}) {
    const Pair p = MakePair(seed, 4, o);
    SceneOptions so = o;
    so.width = 640, so.height = 192, so.min_speed = 1.0f, so.frames = 6, so.lookahead_m = 150;
    const Scene s = *GenerateScene(so, seed);
    pitched += s.trajectory[4].pitch != s.trajectory[5].pitch && s.trajectory[4].roll != 0;
    ASSERT_GT(p.valid.mean().item<double>(), 0.3);
    const double truth = L1(p, p.depth, p.T);
    const double dbl = L1(p, p.depth * 2.0, p.T);
    const double flat = L1(p, torch::full_like(p.depth, 10.0), p.T);
    const double still = L1(p, p.depth, torch::eye(4).unsqueeze(0));
    std::printf("road seed %llu: L1 true %.4f | depth x2 %.4f, 10 m %.4f | identity pose %.4f\n",
                static_cast<unsigned long long>(seed), truth, dbl, flat, still);
    EXPECT_LT(truth, 0.02);
    for (double wrong : {dbl, flat, still}) EXPECT_LT(truth * 2.5, wrong);
  }
  EXPECT_EQ(pitched, 2) << "both drives' cameras are pitched (moving) and rolled";
}

// The right camera (image_03): warping it into the left one with the left depth and the
// stereo transform (left camera -> right camera: x - 0.54 m, as Monodepth2's stereo frame
// "s" uses it) explains the left image; no baseline or the mirrored one does not.
TEST(ReprojectionTest, RightCameraIsTheStereoPartnerAtKittiBaseline) {
  SceneOptions o;
  o.frames = 6;
  o.lookahead_m = 150;
  auto s = GenerateScene(o, 3);
  ASSERT_TRUE(s.ok());
  const Renderer r(&*s);
  const CameraState left = s->trajectory[4];
  const RenderedFrame a = r.RenderAt(left), b = r.RenderAt(RightCamera(left));
  Pair p;
  p.target = ImageTensor(a.bgr);
  p.source = ImageTensor(b.bgr);
  p.depth = DepthTensor(a.depth);
  NormalizedIntrinsics n;
  p.K = IntrinsicsMatrix(n, o.width, o.height).unsqueeze(0);
  p.inv_K = torch::inverse(p.K);
  auto stereo = [](float x) {
    auto T = torch::eye(4).unsqueeze(0);
    T[0][0][3] = x;
    return T;
  };
  p.T = stereo(-kStereoBaselineM);
  auto grid = Project3D(BackprojectDepth(p.depth, p.inv_K), p.K, p.T, o.height, o.width);
  p.valid = (p.depth > 0).logical_and((grid.abs() <= 1).all(-1).unsqueeze(1)).to(torch::kFloat32);
  ASSERT_GT(p.valid.mean().item<double>(), 0.5);
  const double truth = L1(p, p.depth, p.T), none = L1(p, p.depth, stereo(0)),
               mirrored = L1(p, p.depth, stereo(kStereoBaselineM)), half = L1(p, p.depth * 0.5, p.T);
  std::printf("stereo: L1 true %.4f | no baseline %.4f, mirrored %.4f, depth x0.5 %.4f\n", truth, none, mirrored, half);
  EXPECT_LT(truth, 0.02);
  for (double wrong : {none, mirrored, half}) EXPECT_LT(truth * 2.5, wrong);
  // Same height and orientation: the flat road's depth is the same in both cameras' rows.
  EXPECT_FLOAT_EQ(RightCamera(left).y, left.y);
  EXPECT_FLOAT_EQ(RightCamera(left).yaw, left.yaw);
}

}  // namespace
}  // namespace scat::synth
