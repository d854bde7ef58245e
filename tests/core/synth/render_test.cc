// TinyCity rendering against analytic geometry: a flat road's depth from the camera height
// and the pixel row, a façade at a known distance, determinism, texture detail.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

#include "core/io/depth_png.h"
#include "core/synth/renderer.h"

namespace scat::synth {
namespace {

SceneOptions Small(int w = 128, int h = 64) {
  SceneOptions o;
  o.width = w;
  o.height = h;
  o.frames = 8;
  o.lookahead_m = 120;
  return o;
}

Scene Make(const SceneOptions& o, uint64_t seed) {
  auto s = GenerateScene(o, seed);
  EXPECT_TRUE(s.ok()) << s.status();
  return std::move(s).value();
}

int Count(const cv::Mat& label, Surface s) { return cv::countNonZero(label == static_cast<uint8_t>(s)); }

TEST(RenderTest, RoadDepthIsCameraHeightTimesFyOverRowOffset) {
  SceneOptions o = Small();
  o.buildings = false;
  o.object_density = 0;
  o.sway = false;
  const Scene s = Make(o, 3);
  const Renderer r(&s);
  for (float yaw : {0.0f, 0.04f, -0.09f}) {  // a flat road's depth does not depend on yaw
    CameraState cam = s.trajectory[0];
    cam.yaw = yaw;
    RenderedFrame f = r.RenderAt(cam);
    cv::Mat q16 = *DepthToUint16(f.depth), q = *Uint16ToDepth(q16);
    int n = 0;
    double worst = 0, worst_png = 0;
    for (int v = 0; v < o.height; ++v)
      for (int u = 0; u < o.width; ++u) {
        if (f.label.at<uint8_t>(v, u) != static_cast<uint8_t>(Surface::kRoad)) continue;
        const double expect = o.camera_height * s.fy / (v - s.cy);
        if (expect > o.max_depth_m) continue;
        ASSERT_GT(v, s.cy);
        worst = std::max(worst, std::fabs(f.depth.at<float>(v, u) - expect) / expect);
        worst_png = std::max(worst_png, std::fabs(q.at<float>(v, u) - expect));
        ++n;
      }
    std::printf("road, yaw %.2f: %d pixels, max relative depth error %.2e, max PNG error %.2e m\n", yaw, n, worst,
                worst_png);
    EXPECT_GT(n, o.width * o.height / 5) << "the road should fill the lower image";
    EXPECT_LT(worst, 2e-6) << "yaw " << yaw;         // float rounding only
    EXPECT_LE(worst_png, 0.5 / 256 + 1e-4) << "yaw " << yaw;  // the PNG's quantisation step
  }
}

TEST(RenderTest, FacadeFacedSquarelyIsAtItsDistanceEverywhere) {
  SceneOptions o = Small(96, 48);
  o.object_density = 0;
  o.sway = false;
  o.min_facade_height = 20;
  const Scene s = Make(o, 5);
  const Renderer r(&s);
  CameraState cam = s.trajectory[0];
  cam.z = 30;
  cam.yaw = static_cast<float>(M_PI / 2);  // looking straight at the right-hand façade
  RenderedFrame f = r.RenderAt(cam);
  const double dist = s.facade_x[1] - cam.x;
  int n = 0;
  double worst = 0;
  for (int v = 0; v < o.height; ++v)
    for (int u = 0; u < o.width; ++u)
      if (f.label.at<uint8_t>(v, u) == static_cast<uint8_t>(Surface::kFacade)) {
        worst = std::max(worst, std::fabs(f.depth.at<float>(v, u) - dist));
        ++n;
      }
  std::printf("facade at %.3f m: %d pixels, max depth error %.2e m\n", dist, n, worst);
  EXPECT_GT(n, o.width * o.height / 2);
  EXPECT_LT(worst, 1e-4 * dist);
}

TEST(RenderTest, FacadeSeenAlongTheStreetHasPlaneDepth) {
  SceneOptions o = Small();
  o.object_density = 0;
  o.sway = false;
  const Scene s = Make(o, 9);
  const RenderedFrame f = Renderer(&s).Render(2);
  const CameraState& cam = s.trajectory[2];
  int n = 0;
  double worst = 0;
  for (int v = 0; v < o.height; ++v)
    for (int u = 0; u < o.width; ++u) {
      if (f.label.at<uint8_t>(v, u) != static_cast<uint8_t>(Surface::kFacade)) continue;
      const double a = (u - s.cx) / s.fx;  // ray x per unit depth (yaw 0)
      const double expect = (s.facade_x[a > 0 ? 1 : 0] - cam.x) / a;
      worst = std::max(worst, std::fabs(f.depth.at<float>(v, u) - expect) / expect);
      ++n;
    }
  std::printf("facades along the street: %d pixels, max relative depth error %.2e\n", n, worst);
  EXPECT_GT(n, 200);
  EXPECT_LT(worst, 1e-5);
}

TEST(RenderTest, SameSeedSameBytesWhateverTheThreadCount) {
  SceneOptions o = Small();
  const Scene a = Make(o, 11), b = Make(o, 11), c = Make(o, 12);
  const RenderedFrame fa = Renderer(&a, RenderOptions{1}).Render(4);
  const RenderedFrame fb = Renderer(&b, RenderOptions{2}).Render(4);
  const RenderedFrame fc = Renderer(&c, RenderOptions{2}).Render(4);
  EXPECT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(fa.depth, fb.depth, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(fa.label, fb.label, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(fa.bgr, fc.bgr, cv::NORM_L1) / fa.bgr.total(), 5.0);
}

TEST(RenderTest, FullStreetHasEverySurfaceSkyAndTexture) {
  SceneOptions o = Small(320, 96);
  const Scene s = Make(o, 21);
  const RenderedFrame f = Renderer(&s).Render(3);
  for (Surface k : {Surface::kSky, Surface::kRoad, Surface::kPavement, Surface::kFacade})
    EXPECT_GT(Count(f.label, k), 20) << static_cast<int>(k);
  const int objects = Count(f.label, Surface::kCarBody) + Count(f.label, Surface::kFoliage) + Count(f.label, Surface::kPole);
  EXPECT_GT(objects, 20);
  // Sky has no depth; every other pixel within range has one.
  int sky_with_depth = 0, solid_without = 0;
  for (int v = 0; v < o.height; ++v)
    for (int u = 0; u < o.width; ++u) {
      const bool sky = f.label.at<uint8_t>(v, u) == static_cast<uint8_t>(Surface::kSky);
      const float d = f.depth.at<float>(v, u);
      sky_with_depth += sky && d > 0;
      solid_without += !sky && d == 0;
    }
  EXPECT_EQ(sky_with_depth, 0);
  EXPECT_LT(solid_without, o.width * 2) << "only the far road at the horizon is beyond max_depth";
  // Detail: the mean horizontal gradient of the road's luminance is far above a flat colour's.
  cv::Mat grey;
  cv::cvtColor(f.bgr, grey, cv::COLOR_BGR2GRAY);
  double grad = 0;
  int n = 0;
  for (int v = o.height * 3 / 4; v < o.height; ++v)
    for (int u = 1; u < o.width; ++u)
      if (f.label.at<uint8_t>(v, u) == static_cast<uint8_t>(Surface::kRoad) &&
          f.label.at<uint8_t>(v, u - 1) == static_cast<uint8_t>(Surface::kRoad)) {
        grad += std::abs(grey.at<uint8_t>(v, u) - grey.at<uint8_t>(v, u - 1));
        ++n;
      }
  ASSERT_GT(n, 100);
  EXPECT_GT(grad / n, 0.6);  // a flat colour gives ~0 (lighting there is constant)
}

TEST(RenderTest, BadOptionsAreInvalidArgument) {
  SceneOptions o;
  o.max_depth_m = 300;
  EXPECT_EQ(GenerateScene(o, 1).status().code(), StatusCode::kInvalidArgument);
  o = SceneOptions{};
  o.min_speed = 2;
  EXPECT_EQ(GenerateScene(o, 1).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace scat::synth
