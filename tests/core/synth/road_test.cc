// TinyCity's road variety (SceneOptions' road knobs, RoadPreset): exact depth under camera
// pitch and roll, trucks at their true distance, traffic that moves as specified and never
// comes nearer than 2 m in the camera's lane, per-drive appearance that leaves depth alone,
// and the preset's drives actually holding what it promises.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/synth/renderer.h"

namespace scat::synth {
namespace {

Scene Make(const SceneOptions& o, uint64_t seed) {
  auto s = GenerateScene(o, seed);
  EXPECT_TRUE(s.ok()) << s.status();
  return std::move(s).value();
}

SceneOptions SmallRoad(int w = 160, int h = 64) {
  SceneOptions o = RoadPreset(SceneOptions{});
  o.width = w;
  o.height = h;
  o.frames = 10;
  o.lookahead_m = 150;
  return o;
}

// An empty open plain with a straight road: nothing but the road, kerbs and pavements.
SceneOptions EmptyPlain(int w, int h) {
  SceneOptions o;
  o.width = w;
  o.height = h;
  o.frames = 4;
  o.buildings = false;
  o.object_density = 0;
  o.sway = false;
  return o;
}

TEST(RoadTest, RoadDepthUnderPitchAndRollIsThePlaneDepth) {
  const SceneOptions o = EmptyPlain(128, 64);
  const Scene s = Make(o, 5);
  const Renderer r(&s);
  for (const auto& [pitch, roll] : {std::pair{0.03f, 0.0f}, {-0.02f, 0.015f}, {0.01f, -0.02f}}) {
    CameraState cam = s.trajectory[0];
    cam.pitch = pitch;
    cam.roll = roll;
    cam.yaw = 0.02f;
    const CameraBasis b = BasisOf(cam);
    const RenderedFrame f = r.RenderAt(cam);
    int n = 0;
    double worst = 0;
    for (int v = 0; v < o.height; ++v)
      for (int u = 0; u < o.width; ++u) {
        if (f.label.at<uint8_t>(v, u) != static_cast<uint8_t>(Surface::kRoad)) continue;
        // The ray r·x + down·y + forward (camera z = 1) meets y = 0 at t = −height / d_y.
        const double x = (u - s.cx) / s.fx, y = (v - s.cy) / s.fy;
        const double dy = b.right.y * x + b.down.y * y + b.forward.y;
        ASSERT_LT(dy, 0);
        const double expect = -cam.y / dy;
        if (expect > o.max_depth_m) continue;
        worst = std::max(worst, std::fabs(f.depth.at<float>(v, u) - expect) / expect);
        ++n;
      }
    std::printf("pitch %.3f roll %.3f: %d road pixels, max relative error %.2e\n", pitch, roll, n, worst);
    EXPECT_GT(n, o.width * o.height / 10);  // one lane each way: the pavements take the rest
    EXPECT_LT(worst, 1e-5);
  }
  // Pitch down moves the horizon up: more road rows.
  CameraState down = s.trajectory[0], up = s.trajectory[0];
  down.pitch = 0.03f;
  up.pitch = -0.03f;
  EXPECT_GT(cv::countNonZero(r.RenderAt(down).depth > 0), cv::countNonZero(r.RenderAt(up).depth > 0));
}

TEST(RoadTest, PosesCarryPitchAndRoll) {
  CameraState c;
  c.yaw = 0.1f;
  c.pitch = 0.05f;
  c.roll = -0.03f;
  const kitti::Mat34 m = CameraToStreet(c);
  const CameraBasis b = BasisOf(c);
  // Columns are the street images of camera x, y, z; orthonormal.
  const Vec3 cols[3] = {b.right, b.down, b.forward};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(m[0 * 4 + k], cols[k].x, 1e-6);
    EXPECT_NEAR(m[1 * 4 + k], cols[k].y, 1e-6);
    EXPECT_NEAR(m[2 * 4 + k], cols[k].z, 1e-6);
    EXPECT_NEAR(Length(cols[k]), 1.0f, 1e-6);
  }
  EXPECT_NEAR(Dot(b.right, b.down), 0, 1e-6);
  EXPECT_NEAR(Dot(b.right, b.forward), 0, 1e-6);
  EXPECT_NEAR(Dot(b.down, b.forward), 0, 1e-6);
  EXPECT_GT(b.forward.y, -0.06f);  // pitched down 0.05 rad: forward points below the horizon
  EXPECT_NEAR(b.forward.y, -std::sin(0.05f), 1e-6);
  // The right camera sits 0.54 m along the (rolled) right axis.
  const CameraState rc = RightCamera(c);
  EXPECT_NEAR(rc.x - c.x, kStereoBaselineM * b.right.x, 1e-6);
  EXPECT_NEAR(rc.y - c.y, kStereoBaselineM * b.right.y, 1e-6);
  EXPECT_NE(rc.y, c.y);
}

TEST(RoadTest, TruckIsAtItsTrueDistance) {
  const SceneOptions o = EmptyPlain(160, 64);
  Scene s = Make(o, 2);
  const CameraState cam = s.trajectory[0];
  Object t;
  t.kind = ObjectKind::kTruck;
  t.length = 9.0f, t.width = 2.5f, t.height = 3.0f;
  const float rear = cam.z + 6.0f;  // 6 m ahead, heading +z: we see its cargo box's rear
  t.center = V(cam.x, 0, rear + t.length * 0.5f);
  t.box = {V(cam.x - 1.25f, 0, rear), V(cam.x + 1.25f, 3.6f, rear + t.length)};
  t.color = V(0.3f, 0.3f, 0.5f), t.color2 = V(0.8f, 0.8f, 0.8f);
  s.objects.push_back(t);
  const RenderedFrame f = Renderer(&s).RenderAt(cam);
  // The image centre looks straight at the cargo rear (1.0 .. 3.6 m high, the camera at 1.65).
  const int u = static_cast<int>(s.cx), v = static_cast<int>(s.cy);
  EXPECT_EQ(f.label.at<uint8_t>(v, u), static_cast<uint8_t>(Surface::kCargo));
  EXPECT_NEAR(f.depth.at<float>(v, u), 6.0f, 1e-4);
  // Every cargo pixel of the rear face is at 6 m: a plane facing the camera.
  int n = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x)
      if (f.label.at<uint8_t>(y, x) == static_cast<uint8_t>(Surface::kCargo)) {
        EXPECT_NEAR(f.depth.at<float>(y, x), 6.0f, 1e-4);
        ++n;
      }
  EXPECT_GT(n, o.width * o.height / 8) << "a truck 6 m ahead fills much of the frame";
}

TEST(RoadTest, TrafficMovesAsSpecifiedAndKeepsItsDistance) {
  SceneOptions o = SmallRoad();
  o.frames = 60;
  int followers = 0, oncoming = 0, ego_lane = 0, near = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const Scene s = Make(o, seed);
    ASSERT_TRUE(s.has_movers);
    std::vector<Object> at;
    for (int t : {0, 30, 59}) {
      PlaceObjectsAt(s, static_cast<float>(t), &at);
      ASSERT_EQ(at.size(), s.objects.size());
      const CameraState& cam = s.trajectory[t];
      for (size_t i = 0; i < at.size(); ++i) {
        const Object& a = s.objects[i];
        const float expect = a.vz * t + (a.follows ? cam.z : 0.0f);
        EXPECT_NEAR(at[i].center.z - a.center.z, expect, 1e-3);
        EXPECT_NEAR(at[i].box.lo.z - a.box.lo.z, expect, 1e-3);
        if (!a.follows) continue;
        // Same-direction traffic in the camera's lane stays ahead, at least 2 m away.
        // (The camera sways up to 0.3 lane widths about its lane's centre, a vehicle 0.25 m.)
        if (std::fabs(a.center.x - s.trajectory[0].x) < 1.4f) {
          const float gap = at[i].box.lo.z - cam.z;
          EXPECT_GE(gap, 2.0f - 1e-3) << "seed " << seed << " frame " << t;
          if (t == 0) {
            ++ego_lane;
            if (gap < 12.0f) ++near;
          }
        }
      }
    }
    for (const Object& a : s.objects) {
      followers += a.follows;
      oncoming += a.vz < -0.5f;
      if (a.vz < -0.5f) {
        EXPECT_LT(a.center.x, 0.0f) << "oncoming traffic drives left of the centre line";
      }
    }
  }
  std::printf("8 drives: %d following vehicles (%d in the camera's lane, %d of them within 12 m), %d oncoming\n",
              followers, ego_lane, near, oncoming);
  EXPECT_GT(followers, 40);
  EXPECT_GE(ego_lane, 8);
  EXPECT_GE(near, 4);
  EXPECT_GT(oncoming, 8);
}

TEST(RoadTest, MovingTrafficIsRenderedWhereItIs) {
  SceneOptions o = SmallRoad(192, 64);
  o.randomize_appearance = false;
  const Scene s = Make(o, 3);
  const Renderer r(&s);
  // Frame t rendered through the renderer equals a static scene holding the objects placed
  // at t, rendered from the same camera.
  for (int t : {0, 7}) {
    Scene placed = s;
    PlaceObjectsAt(s, static_cast<float>(t), &placed.objects);
    placed.has_movers = false;
    const RenderedFrame a = r.Render(t), b = Renderer(&placed).RenderAt(s.trajectory[t]);
    EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0) << "frame " << t;
    EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0.0) << "frame " << t;
  }
  // And the vehicles do move: frame 7's depth differs from what frame 7's camera sees of
  // the objects frozen at time 0.
  Scene frozen = s;
  frozen.has_movers = false;
  const RenderedFrame moving = r.Render(7), still = Renderer(&frozen).RenderAt(s.trajectory[7]);
  EXPECT_GT(cv::norm(moving.depth, still.depth, cv::NORM_L1), 0.0);
}

TEST(RoadTest, AppearanceChangesPixelsNotDepth) {
  SceneOptions plain = SmallRoad();
  plain.randomize_appearance = false;
  SceneOptions look = plain;
  look.randomize_appearance = true;
  const Scene a = Make(plain, 4), b = Make(look, 4);
  const RenderedFrame fa = Renderer(&a).Render(2), fb = Renderer(&b).Render(2);
  EXPECT_EQ(cv::norm(fa.depth, fb.depth, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(fa.bgr, fb.bgr, cv::NORM_L1) / fa.bgr.total(), 2.0);
  // Deterministic: the same seed renders the same bytes with 1 and 2 threads.
  const RenderedFrame f1 = Renderer(&b, RenderOptions{1}).Render(2), f2 = Renderer(&b, RenderOptions{2}).Render(2);
  EXPECT_EQ(cv::norm(f1.bgr, f2.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(f1.bgr, fb.bgr, cv::NORM_INF), 0.0);
}

TEST(RoadTest, PresetDrivesHoldLanesTrafficTrucksOverpassesAndOpenSides) {
  const SceneOptions o = SmallRoad();
  int multi_lane = 0, open_sides = 0, overpasses = 0, trucks = 0, buses = 0, pitched = 0;
  const int drives = 16;
  for (uint64_t seed = 100; seed < 100 + drives; ++seed) {
    const Scene s = Make(o, seed);
    multi_lane += s.lanes[0] > 1 || s.lanes[1] > 1;
    open_sides += s.open[0] + s.open[1];
    bool bridge = false;
    for (const Object& ob : s.objects) {
      bridge |= ob.kind == ObjectKind::kBridge;
      trucks += ob.kind == ObjectKind::kTruck;
      buses += ob.kind == ObjectKind::kBus;
    }
    overpasses += bridge;
    pitched += s.trajectory[0].pitch != 0 && s.trajectory[0].roll != 0 && s.trajectory[0].pitch != s.trajectory[5].pitch;
    EXPECT_NE(s.white_balance.x, 1.0f);
  }
  std::printf("%d drives: %d multi-lane, %d open sides, %d with overpasses, %d trucks, %d buses, %d pitched\n",
              drives, multi_lane, open_sides, overpasses, trucks, buses, pitched);
  EXPECT_GE(multi_lane, drives / 2);
  EXPECT_GE(open_sides, drives / 3);
  EXPECT_GE(overpasses, 2);
  EXPECT_GE(trucks, drives);
  EXPECT_GE(buses, drives / 2);
  EXPECT_EQ(pitched, drives);
}

TEST(RoadTest, BadRoadOptionsAreInvalidArgument) {
  SceneOptions o;
  o.max_lanes_per_direction = 0;
  EXPECT_EQ(GenerateScene(o, 1).status().code(), StatusCode::kInvalidArgument);
  o = SceneOptions{};
  o.traffic = -1;
  EXPECT_EQ(GenerateScene(o, 1).status().code(), StatusCode::kInvalidArgument);
  o = SceneOptions{};
  o.camera_height_jitter = 1.5f;  // 1.65 − 1.5 < 0.3 m
  EXPECT_EQ(GenerateScene(o, 1).status().code(), StatusCode::kInvalidArgument);
  o = SceneOptions{};
  o.max_pitch_deg = 30;
  EXPECT_EQ(GenerateScene(o, 1).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace scat::synth
