#include "core/synth/scene.h"

#include <algorithm>
#include <cmath>

#include "core/kitti/poses.h"
#include "core/synth/texture_bake.h"

namespace scat::synth {
namespace {
constexpr float kPi = 3.14159265358979f;

Vec3 Pick(Rng& rng, std::initializer_list<Vec3> palette) {
  return palette.begin()[rng.Int(0, static_cast<int>(palette.size()) - 1)];
}
Vec3 Jitter(Rng& rng, Vec3 c, float amount) {
  return c * V(1 + amount * static_cast<float>(rng.Uniform(-1, 1)), 1 + amount * static_cast<float>(rng.Uniform(-1, 1)),
               1 + amount * static_cast<float>(rng.Uniform(-1, 1)));
}
float U(Rng& rng, float lo, float hi) { return static_cast<float>(rng.Uniform(lo, hi)); }

void BuildTrajectory(const SceneOptions& o, Rng& rng, Rng& extra, Scene* s) {
  const float base = U(rng, o.min_speed, o.max_speed);
  const float period = U(rng, 60, 200), phase = U(rng, 0, 2 * kPi);
  const float lambda = U(rng, 40, 120), phase2 = U(rng, 0, 2 * kPi);
  const float yaw_amp = o.sway ? U(rng, 0.3f, 1.0f) * o.max_yaw_deg * kPi / 180 : 0.0f;
  const float amp = std::min(std::tan(yaw_amp) * lambda / (2 * kPi), 0.3f * s->lane_w);
  // The road-variety draws come from their own stream, so that the classic street's draws
  // stay the same whatever these options are.
  const int lane = s->lanes[1] > 1 ? extra.Int(0, s->lanes[1] - 1) : 0;
  const float lane_x = (static_cast<float>(lane) + 0.5f) * s->lane_w;
  float height = o.camera_height, pitch0 = 0, pitch_amp = 0, roll = 0, pitch_period = 1;
  if (o.camera_height_jitter > 0) height += U(extra, -o.camera_height_jitter, o.camera_height_jitter);
  if (o.max_pitch_deg > 0) {
    pitch0 = U(extra, -o.max_pitch_deg, o.max_pitch_deg) * kPi / 180;
    pitch_amp = 0.1f * o.max_pitch_deg * kPi / 180;
    pitch_period = U(extra, 8, 30);
  }
  if (o.max_roll_deg > 0) roll = U(extra, -o.max_roll_deg, o.max_roll_deg) * kPi / 180;
  float z = 0;
  for (int i = 0; i < o.frames; ++i) {
    CameraState c;
    const float w = 2 * kPi * z / lambda + phase2;
    c.x = lane_x + amp * std::sin(w);
    c.y = height;
    c.z = z;
    c.yaw = std::atan(amp * 2 * kPi / lambda * std::cos(w));
    if (pitch_amp > 0) c.pitch = pitch0 + pitch_amp * std::sin(2 * kPi * i / pitch_period);
    c.roll = roll;
    c.time = static_cast<float>(i);
    s->trajectory.push_back(c);
    const float v = base * (1 + 0.15f * std::sin(2 * kPi * i / period + phase));
    z += std::clamp(v, o.min_speed, o.max_speed);
  }
}

void BuildBuildings(const SceneOptions& o, Rng& rng, Scene* s) {
  for (int side = 0; side < 2; ++side) {
    auto& list = s->buildings[side];
    float z = s->z_min;
    while (o.buildings && !s->open[side] && z < s->z_max) {
      Building b;
      b.z0 = z;
      b.z1 = std::min(z + U(rng, 6, 22), s->z_max);
      b.height = U(rng, o.min_facade_height, o.max_facade_height);
      b.material = rng.Chance(0.55) ? 0 : 1;
      if (b.material == 0)
        b.tint = Jitter(rng, Pick(rng, {V(0.78f, 0.36f, 0.26f), V(0.56f, 0.33f, 0.24f), V(0.85f, 0.68f, 0.48f),
                                        V(0.6f, 0.55f, 0.52f), V(0.7f, 0.45f, 0.35f)}), 0.08f);
      else
        b.tint = Jitter(rng, Pick(rng, {V(0.9f, 0.85f, 0.72f), V(0.92f, 0.92f, 0.9f), V(0.9f, 0.8f, 0.55f),
                                        V(0.65f, 0.75f, 0.82f), V(0.88f, 0.62f, 0.52f), V(0.62f, 0.62f, 0.6f)}), 0.06f);
      b.frame_color = Pick(rng, {V(0.85f, 0.85f, 0.83f), V(0.15f, 0.15f, 0.16f), V(0.35f, 0.22f, 0.14f)});
      b.ground_floor_h = U(rng, 3.5f, 4.5f);
      b.floor_h = U(rng, 2.8f, 3.4f);
      b.win_w = U(rng, 0.9f, 1.6f);
      b.win_h = U(rng, 1.2f, 1.8f);
      b.win_spacing = U(rng, std::max(b.win_w + 0.8f, 2.2f), 3.8f);
      b.seed = static_cast<uint32_t>(rng.Next());
      const float width = b.z1 - b.z0;
      b.patch_u = static_cast<float>(b.seed % 97u) * 0.37f;
      b.bays = std::max(1, static_cast<int>(width / 4.5f));
      b.bay_w = width / b.bays;
      b.win_cols = static_cast<int>((width - 1.0f) / b.win_spacing);
      b.win_margin = (width - b.win_cols * b.win_spacing) * 0.5f;
      s->max_building_h = std::max(s->max_building_h, b.height);
      z = b.z1;
      list.push_back(b);
    }
    auto& lut = s->building_lut[side];
    const size_t bins = static_cast<size_t>(std::ceil((s->z_max - s->z_min) * 0.5f)) + 1;
    lut.assign(bins, 0);
    size_t i = 0;
    for (size_t k = 0; k < bins && !list.empty(); ++k) {
      const float zb = s->z_min + 2.0f * k;
      while (i + 1 < list.size() && list[i].z1 <= zb) ++i;
      lut[k] = static_cast<uint16_t>(i);
    }
  }
}

void AddCars(Rng& rng, float density, int side, Scene* s) {
  if (s->park_w[side] < 1.5f || density <= 0) return;
  const float x = side == 0 ? s->edge_x[0] + s->park_w[0] * 0.5f : s->edge_x[1] - s->park_w[1] * 0.5f;
  const double p = std::min(1.0, 0.8 * density);
  for (float z = s->z_min + 5; z < s->z_max - 10;) {
    z += rng.Chance(0.12) ? U(rng, 8, 25) : U(rng, 0.6f, 4.0f);
    const bool van = rng.Chance(0.12);
    Object c;
    c.kind = ObjectKind::kCar;
    c.length = van ? U(rng, 4.8f, 5.6f) : U(rng, 3.7f, 4.8f);
    c.width = U(rng, 1.68f, 1.9f);
    c.height = U(rng, 0.82f, 0.98f);
    const float top = van ? U(rng, 1.8f, 2.1f) : U(rng, 1.38f, 1.55f);
    const float cx = x + U(rng, -0.12f, 0.12f), cz = z + c.length * 0.5f;
    z += c.length;
    if (!rng.Chance(p)) continue;
    c.center = V(cx, 0, cz);
    c.box = {V(cx - c.width * 0.5f, 0, cz - c.length * 0.5f), V(cx + c.width * 0.5f, top, cz + c.length * 0.5f)};
    c.color = Jitter(rng, Pick(rng, {V(0.8f, 0.8f, 0.8f), V(0.03f, 0.03f, 0.035f), V(0.45f, 0.46f, 0.48f),
                                     V(0.2f, 0.2f, 0.21f), V(0.6f, 0.05f, 0.04f), V(0.05f, 0.1f, 0.35f),
                                     V(0.15f, 0.3f, 0.6f), V(0.1f, 0.25f, 0.12f), V(0.6f, 0.52f, 0.38f)}), 0.1f);
    c.seed = static_cast<uint32_t>(rng.Next());
    s->objects.push_back(c);
  }
}

void AddStreetFurniture(Rng& rng, float density, int side, Scene* s) {
  if (density <= 0) return;
  const float dir = side == 0 ? -1.0f : 1.0f;  // from the road towards the façade
  const float pave = std::fabs(s->facade_x[side] - s->edge_x[side]);
  std::vector<float> tree_z;
  if (pave >= 2.4f && rng.Chance(0.75)) {
    for (float z = s->z_min + U(rng, 0, 8); z < s->z_max - 5; z += U(rng, 7, 14) / density) {
      Object t;
      t.kind = ObjectKind::kTree;
      const float x = s->edge_x[side] + dir * U(rng, 0.8f, 1.2f);
      t.length = U(rng, 1.3f, 2.4f);
      t.width = U(rng, 3.2f, 5.0f);
      t.height = U(rng, 0.1f, 0.2f);
      t.center = V(x, 0, z);
      t.box = {V(x - t.length, 0, z - t.length), V(x + t.length, t.width + t.length, z + t.length)};
      t.color = Jitter(rng, Pick(rng, {V(0.35f, 0.55f, 0.2f), V(0.25f, 0.45f, 0.18f), V(0.45f, 0.55f, 0.22f)}), 0.1f);
      t.seed = static_cast<uint32_t>(rng.Next());
      s->objects.push_back(t);
      tree_z.push_back(z);
    }
  }
  for (float z = s->z_min + U(rng, 0, 20); z < s->z_max - 5; z += U(rng, 18, 35) / density) {
    bool clash = false;
    for (float tz : tree_z) clash |= std::fabs(tz - z) < 2.5f;
    if (clash) continue;
    Object p;
    p.kind = ObjectKind::kPole;
    const float x = s->edge_x[side] + dir * 0.45f;
    p.length = U(rng, 5.5f, 8.0f);
    p.width = U(rng, 0.07f, 0.1f);
    p.center = V(x, 0, z);
    p.box = {V(x - p.width, 0, z - p.width), V(x + p.width, p.length, z + p.width)};
    p.color = Pick(rng, {V(0.35f, 0.36f, 0.37f), V(0.12f, 0.18f, 0.14f), V(0.55f, 0.55f, 0.55f)});
    p.seed = static_cast<uint32_t>(rng.Next());
    s->objects.push_back(p);
  }
  for (const Building& b : s->buildings[side]) {
    if (!rng.Chance(0.3 * std::min(density, 2.0f))) continue;
    const int n = rng.Int(2, 6);
    float z = U(rng, b.z0 + 0.5f, std::max(b.z0 + 0.6f, b.z1 - 5.0f));
    for (int i = 0; i < n && z < b.z1 - 0.5f; ++i) {
      Object u;
      u.kind = ObjectKind::kBush;
      u.length = U(rng, 0.4f, 0.8f);
      const float x = s->facade_x[side] - dir * (u.length + 0.05f);
      u.width = u.length * 0.5f;  // centre height
      u.center = V(x, 0, z);
      u.box = {V(x - u.length, 0, z - u.length), V(x + u.length, u.width + u.length, z + u.length)};
      u.color = Jitter(rng, V(0.22f, 0.42f, 0.16f), 0.15f);
      u.seed = static_cast<uint32_t>(rng.Next());
      s->objects.push_back(u);
      z += u.length * U(rng, 1.2f, 1.8f);
    }
  }
}

void BuildLight(Rng& rng, Scene* s) {
  // Mostly along the street, where the sun reaches the road between the façades.
  const float el = U(rng, 22, 65) * kPi / 180;
  const float az = rng.Chance(0.6) ? U(rng, -0.9f, 0.9f) + (rng.Chance(0.5) ? kPi : 0.0f) : U(rng, 0, 2 * kPi);
  s->sun_dir = V(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  const float warm = U(rng, 0, 1) * (1.2f - el);
  const bool overcast = rng.Chance(0.2);
  s->sun_color = V(1.0f, 0.94f - 0.12f * warm, 0.85f - 0.25f * warm) * (U(rng, 2.6f, 3.3f) * (overcast ? 0.35f : 1.0f));
  s->sky_ambient = V(0.36f, 0.44f, 0.58f) * (U(rng, 0.8f, 1.15f) * (overcast ? 1.7f : 1.0f));
  s->ground_bounce = V(0.2f, 0.19f, 0.17f);
  s->sky_zenith = overcast ? V(0.55f, 0.58f, 0.62f) : Jitter(rng, V(0.22f, 0.42f, 0.82f), 0.1f);
  s->sky_horizon = overcast ? V(0.78f, 0.79f, 0.8f) : Jitter(rng, V(0.7f, 0.79f, 0.9f), 0.04f);
  s->haze_color = s->sky_horizon * 0.9f;
  s->exposure = U(rng, 0.9f, 1.1f);
}

Vec3 VehicleColor(Rng& rng) {
  return Jitter(rng, Pick(rng, {V(0.8f, 0.8f, 0.8f), V(0.03f, 0.03f, 0.035f), V(0.45f, 0.46f, 0.48f),
                                V(0.2f, 0.2f, 0.21f), V(0.6f, 0.05f, 0.04f), V(0.05f, 0.1f, 0.35f),
                                V(0.15f, 0.3f, 0.6f), V(0.1f, 0.25f, 0.12f), V(0.6f, 0.52f, 0.38f)}), 0.1f);
}

// One moving vehicle with its rear (heading +1) or front (−1) at z = z_back, lane centre x.
Object MakeVehicle(Rng& rng, const SceneOptions& o, float x, float z_back, int heading) {
  Object v;
  v.heading = static_cast<int8_t>(heading);
  v.color = VehicleColor(rng);
  const bool large = rng.Chance(o.large_vehicle_share);
  float top;
  if (large && rng.Chance(0.6)) {
    v.kind = ObjectKind::kTruck;
    v.length = U(rng, 6.5f, 12.0f);
    v.width = U(rng, 2.35f, 2.55f);
    v.height = U(rng, 2.7f, 3.3f);  // cab
    top = std::max(v.height, U(rng, 3.0f, 4.0f));
    v.color2 = Pick(rng, {V(0.85f, 0.85f, 0.83f), V(0.6f, 0.62f, 0.64f), V(0.55f, 0.12f, 0.08f),
                          V(0.12f, 0.22f, 0.45f), V(0.75f, 0.6f, 0.2f), V(0.2f, 0.32f, 0.2f)});
  } else if (large) {
    v.kind = ObjectKind::kBus;
    v.length = U(rng, 10.0f, 13.0f);
    v.width = U(rng, 2.45f, 2.55f);
    v.height = U(rng, 2.9f, 3.3f);
    top = v.height;
    v.color2 = V(0.85f, 0.85f, 0.85f);
  } else {
    const bool van = rng.Chance(0.15);
    v.kind = ObjectKind::kCar;
    v.length = van ? U(rng, 4.8f, 5.6f) : U(rng, 3.7f, 4.8f);
    v.width = U(rng, 1.68f, 1.9f);
    v.height = U(rng, 0.82f, 0.98f);
    top = van ? U(rng, 1.8f, 2.1f) : U(rng, 1.38f, 1.55f);
  }
  const float cx = x + U(rng, -0.25f, 0.25f), cz = z_back + heading * v.length * 0.5f;
  v.center = V(cx, 0, cz);
  v.box = {V(cx - v.width * 0.5f, 0, cz - v.length * 0.5f), V(cx + v.width * 0.5f, top, cz + v.length * 0.5f)};
  // Car shading puts the rear lights on the face whose normal sign matches seed's low bit.
  v.seed = static_cast<uint32_t>(rng.Next() & ~1ULL) | (heading > 0 ? 0u : 1u);
  return v;
}

// Traffic in every lane: same-direction queues move with the camera (at a slow drift of
// their own, one per lane so that a queue never overlaps itself), oncoming vehicles pass.
void AddTraffic(const SceneOptions& o, Rng& rng, Scene* s) {
  const int frames = static_cast<int>(s->trajectory.size());
  const float ego_x = s->trajectory.front().x;
  const float path = s->trajectory.back().z;
  const double keep = std::min(1.0, 0.75 * o.traffic);
  for (int k = 0; k < s->lanes[1]; ++k) {
    const float x = (k + 0.5f) * s->lane_w;
    const bool ego_lane = std::fabs(x - ego_x) < 0.5f * s->lane_w;
    float drift = U(rng, -0.04f, 0.04f);  // metres per frame relative to the camera
    float g = ego_lane ? (rng.Chance(0.7) ? U(rng, 2.0f, 12.0f) : U(rng, 12.0f, 40.0f)) : U(rng, -30.0f, 4.0f);
    if (ego_lane) drift = std::max(drift, (2.0f - g) / std::max(1, frames));  // never nearer than 2 m
    while (g < 140.0f) {
      Object v = MakeVehicle(rng, o, x, g, +1);
      const float len = v.length;
      if (rng.Chance(keep) || (ego_lane && g < 12.0f)) {
        v.follows = true;
        v.vz = drift;
        s->objects.push_back(v);
      }
      g += len + U(rng, 1.5f, 6.0f) + (rng.Chance(0.35) ? U(rng, 5.0f, 30.0f) / std::max(0.2f, o.traffic) : 0.0f);
    }
  }
  for (int k = 0; k < s->lanes[0]; ++k) {
    const float x = -(k + 0.5f) * s->lane_w;
    const float speed = U(rng, 0.6f, 2.2f);
    for (float z = -20.0f + U(rng, 0, 15); z < path + speed * frames + 150.0f;) {
      Object v = MakeVehicle(rng, o, x, z, -1);
      // Its front at z at frame 0, driving towards −z.
      const float shift = v.length;
      v.center.z += shift, v.box.lo.z += shift, v.box.hi.z += shift;
      v.vz = -speed;
      const float len = v.length;
      if (rng.Chance(keep)) s->objects.push_back(v);
      z += len + U(rng, 6.0f, 40.0f) / std::max(0.2f, o.traffic);
    }
  }
  s->has_movers = true;
}

Object StaticBox(ObjectKind kind, Vec3 lo, Vec3 hi, Vec3 color, uint32_t seed) {
  Object b;
  b.kind = kind;
  b.box = {lo, hi};
  b.center = V((lo.x + hi.x) * 0.5f, lo.y, (lo.z + hi.z) * 0.5f);
  b.length = hi.z - lo.z;
  b.width = hi.x - lo.x;
  b.height = hi.y - lo.y;
  b.color = color;
  b.seed = seed;
  return b;
}

void AddOverpasses(Rng& rng, Scene* s) {
  const float path = s->trajectory.back().z;
  const int n = rng.Int(1, 3);
  for (int i = 0; i < n; ++i) {
    const float z0 = U(rng, 15.0f, path + 120.0f), deck = U(rng, 8.0f, 16.0f);
    const float clear = U(rng, 4.8f, 7.0f), thick = U(rng, 0.9f, 1.6f);
    const Vec3 grey = Jitter(rng, V(0.62f, 0.61f, 0.58f), 0.08f);
    const float x0 = s->facade_x[0] - 30.0f, x1 = s->facade_x[1] + 30.0f;
    s->objects.push_back(StaticBox(ObjectKind::kBridge, V(x0, clear, z0), V(x1, clear + thick, z0 + deck), grey,
                                   static_cast<uint32_t>(rng.Next())));
    for (int side = 0; side < 2; ++side) {
      const float dir = side ? 1.0f : -1.0f;
      const float px = s->edge_x[side] + dir * U(rng, 0.8f, 2.5f), hw = U(rng, 0.35f, 0.8f);
      for (float pz = z0 + 1.0f; pz < z0 + deck - 0.5f; pz += U(rng, 4.0f, 8.0f))
        s->objects.push_back(StaticBox(ObjectKind::kPillar, V(px - hw, 0, pz - hw), V(px + hw, clear, pz + hw),
                                       grey * 0.95f, static_cast<uint32_t>(rng.Next())));
    }
  }
}

// An open side: hedges or fences along the pavement's outer edge, with gaps, and trees
// scattered over the grass out to a tree line 25–60 m from the road.
void AddOpenSide(Rng& rng, int side, Scene* s) {
  const float dir = side ? 1.0f : -1.0f, edge = s->facade_x[side];
  const int boundary = rng.Int(0, 2);  // 0 nothing, 1 hedge, 2 fence
  for (float z = s->z_min; boundary > 0 && z < s->z_max;) {
    const float len = U(rng, 6.0f, 40.0f);
    if (rng.Chance(0.8)) {
      if (boundary == 1) {
        const float h = U(rng, 0.8f, 2.4f), d = U(rng, 0.6f, 1.4f);
        const float xa = edge + dir * 0.1f, xb = edge + dir * (0.1f + d);
        s->objects.push_back(StaticBox(ObjectKind::kHedge, V(std::min(xa, xb), 0, z), V(std::max(xa, xb), h, z + len),
                                       Jitter(rng, V(0.25f, 0.42f, 0.17f), 0.15f), static_cast<uint32_t>(rng.Next())));
      } else {
        const float h = U(rng, 0.9f, 2.0f), xa = edge + dir * 0.1f, xb = edge + dir * 0.16f;
        s->objects.push_back(StaticBox(ObjectKind::kFence, V(std::min(xa, xb), 0, z), V(std::max(xa, xb), h, z + len),
                                       Pick(rng, {V(0.5f, 0.5f, 0.5f), V(0.3f, 0.35f, 0.3f), V(0.6f, 0.5f, 0.35f)}),
                                       static_cast<uint32_t>(rng.Next())));
      }
    }
    z += len + U(rng, 1.0f, 10.0f);
  }
  const float line = U(rng, 25.0f, 60.0f);
  for (float z = s->z_min; z < s->z_max; z += U(rng, 3.0f, 9.0f)) {
    const bool far = rng.Chance(0.7);
    Object t;
    t.kind = ObjectKind::kTree;
    const float x = edge + dir * (far ? line + U(rng, -3.0f, 8.0f) : U(rng, 3.0f, line));
    t.length = far ? U(rng, 2.5f, 5.0f) : U(rng, 1.5f, 3.5f);
    t.width = far ? U(rng, 5.0f, 10.0f) : U(rng, 3.5f, 7.0f);
    t.height = U(rng, 0.15f, 0.35f);
    if (!far && rng.Chance(0.6)) continue;
    t.center = V(x, 0, z);
    t.box = {V(x - t.length, 0, z - t.length), V(x + t.length, t.width + t.length, z + t.length)};
    t.color = Jitter(rng, Pick(rng, {V(0.3f, 0.5f, 0.2f), V(0.22f, 0.4f, 0.16f), V(0.42f, 0.5f, 0.22f)}), 0.12f);
    t.seed = static_cast<uint32_t>(rng.Next());
    s->objects.push_back(t);
  }
}

void DrawAppearance(Rng& rng, Scene* s) {
  const float r = U(rng, 0.85f, 1.15f), b = U(rng, 0.85f, 1.15f), g = 1.0f;
  const float norm = 3.0f / (r + g + b);
  s->white_balance = V(r * norm, g * norm, b * norm);
  s->exposure *= U(rng, 0.7f, 1.35f);
  s->contrast = U(rng, 0.85f, 1.2f);
  s->vignette = U(rng, 0.0f, 0.35f);
  s->noise_sigma = U(rng, 0.0f, 4.0f);
  s->blur_sigma = rng.Chance(0.5) ? U(rng, 0.3f, 1.0f) : 0.0f;
}
}  // namespace

Status ValidateSceneOptions(const SceneOptions& o) {
  if (o.width < 4 || o.height < 4 || o.width > 8192 || o.height > 8192)
    return InvalidArgumentError("image size must be 4..8192 per side");
  if (o.frames < 1 || o.frames > 1000000) return InvalidArgumentError("frames must be 1..1000000");
  if (!(o.fx > 0 && o.fy > 0)) return InvalidArgumentError("focal lengths must be positive");
  if (!(o.min_speed > 0 && o.min_speed <= o.max_speed)) return InvalidArgumentError("need 0 < min_speed <= max_speed");
  if (!(o.camera_height > 0.3f && o.camera_height < 5)) return InvalidArgumentError("camera_height must be in (0.3, 5) m");
  if (!(o.min_lane_width >= 2 && o.min_lane_width <= o.max_lane_width)) return InvalidArgumentError("bad lane widths");
  if (!(o.min_pavement_width >= 1 && o.min_pavement_width <= o.max_pavement_width)) return InvalidArgumentError("bad pavement widths");
  if (!(o.min_facade_height > o.camera_height + 1 && o.min_facade_height <= o.max_facade_height))
    return InvalidArgumentError("façade heights must exceed the camera height and be ordered");
  if (!(o.max_depth_m > 1 && o.max_depth_m < 255.9f)) return InvalidArgumentError("max_depth_m must be in (1, 255.9)");
  if (o.object_density < 0 || o.object_density > 10) return InvalidArgumentError("object_density must be 0..10");
  if (o.max_yaw_deg < 0 || o.max_yaw_deg > 20) return InvalidArgumentError("max_yaw_deg must be 0..20");
  if (o.max_lanes_per_direction < 1 || o.max_lanes_per_direction > 4)
    return InvalidArgumentError("max_lanes_per_direction must be 1..4");
  if (o.traffic < 0 || o.traffic > 5) return InvalidArgumentError("traffic must be 0..5");
  if (o.large_vehicle_share < 0 || o.large_vehicle_share > 1) return InvalidArgumentError("large_vehicle_share must be 0..1");
  if (o.open_side_prob < 0 || o.open_side_prob > 1) return InvalidArgumentError("open_side_prob must be 0..1");
  if (o.overpass_prob < 0 || o.overpass_prob > 1) return InvalidArgumentError("overpass_prob must be 0..1");
  if (o.camera_height_jitter < 0 || o.camera_height - o.camera_height_jitter <= 0.3f)
    return InvalidArgumentError("camera_height_jitter must be >= 0 and keep the camera above 0.3 m");
  if (o.max_pitch_deg < 0 || o.max_pitch_deg > 10) return InvalidArgumentError("max_pitch_deg must be 0..10");
  if (o.max_roll_deg < 0 || o.max_roll_deg > 10) return InvalidArgumentError("max_roll_deg must be 0..10");
  if (!(o.photo_texture_prob >= 0 && o.photo_texture_prob <= 1))
    return InvalidArgumentError("photo_texture_prob must be 0..1");
  if (o.photo_texture_prob > 0 && (!o.photo_textures || o.photo_textures->empty()))
    return InvalidArgumentError("photo_texture_prob > 0 needs photo textures");
  return Status::Ok();
}

StatusOr<Scene> GenerateScene(const SceneOptions& options, uint64_t seed) {
  RETURN_IF_ERROR(ValidateSceneOptions(options));
  Scene s;
  s.options = options;
  s.seed = seed;
  s.fx = options.fx * options.width;
  s.fy = options.fy * options.height;
  s.cx = options.cx * options.width;
  s.cy = options.cy * options.height;
  Rng rng(seed * 0x2545f4914f6cdd1dULL + 0x1234567ULL);
  Rng extra(seed * 0x9e3779b97f4a7c15ULL + 0x7654321ULL);  // road variety only
  s.noise_seed = static_cast<uint32_t>(rng.Next());
  s.lane_w = U(rng, options.min_lane_width, options.max_lane_width);
  for (int side = 0; side < 2; ++side) s.park_w[side] = rng.Chance(0.75) ? U(rng, 2.0f, 2.4f) : 0.3f;
  if (options.max_lanes_per_direction > 1)
    for (int side = 0; side < 2; ++side) s.lanes[side] = extra.Int(1, options.max_lanes_per_direction);
  if (options.open_side_prob > 0)
    for (int side = 0; side < 2; ++side) s.open[side] = extra.Chance(options.open_side_prob);
  s.edge_x[0] = -(s.lanes[0] * s.lane_w + s.park_w[0]);
  s.edge_x[1] = s.lanes[1] * s.lane_w + s.park_w[1];
  s.facade_x[0] = s.edge_x[0] - U(rng, options.min_pavement_width, options.max_pavement_width);
  s.facade_x[1] = s.edge_x[1] + U(rng, options.min_pavement_width, options.max_pavement_width);
  s.kerb_h = U(rng, 0.1f, 0.16f);
  s.dash_len = U(rng, 2.5f, 4.0f);
  s.dash_gap = s.dash_len * U(rng, 1.5f, 3.0f);
  BuildTrajectory(options, rng, extra, &s);
  s.z_max = s.trajectory.back().z + options.lookahead_m;
  BuildBuildings(options, rng, &s);
  for (int side = 0; side < 2; ++side) AddCars(rng, options.object_density, side, &s);
  for (int side = 0; side < 2; ++side) AddStreetFurniture(rng, options.object_density, side, &s);
  BuildLight(rng, &s);
  const TextureSet& tex = SharedTextures();
  s.asphalt = &tex.asphalt;
  s.paving = &tex.paving;
  s.brick = &tex.brick;
  s.plaster = &tex.plaster;
  s.foliage = &tex.foliage;
  s.clouds = &tex.clouds;
  s.asphalt_gain = U(rng, 0.8f, 1.3f);
  s.paving_tint = Jitter(rng, V(1, 1, 1), 0.08f);
  s.tex_offset = U(rng, 0, 100);
  if (options.photo_texture_prob > 0) {
    // Its own generator: every other draw of the drive stays what it is without photos.
    Rng photo(seed * 0xd1342543de82ef95ULL + 0x5eed5ULL);
    const auto& tiles = *options.photo_textures;
    auto swap = [&](const Texture** material) {
      if (photo.Chance(options.photo_texture_prob)) *material = &tiles[photo.Int(0, static_cast<int>(tiles.size()) - 1)];
    };
    swap(&s.asphalt);
    swap(&s.paving);
    swap(&s.brick);
    swap(&s.plaster);
    swap(&s.foliage);
    swap(&s.vehicle_photo);
  }
  for (int side = 0; side < 2; ++side)
    if (s.open[side]) AddOpenSide(extra, side, &s);
  s.grass_tint_mix = U(extra, 0.0f, 1.0f);
  if (options.overpass_prob > 0 && extra.Chance(options.overpass_prob)) AddOverpasses(extra, &s);
  if (options.traffic > 0) AddTraffic(options, extra, &s);
  if (options.randomize_appearance) DrawAppearance(extra, &s);
  if (s.objects.size() > 65535) return InternalError("too many objects for the renderer's tile lists");
  return s;
}

namespace {
// Yaw about the street's up axis, then pitch about the camera's x axis (positive looks
// down), then roll about its optical axis. With pitch = roll = 0 this is exactly the
// yaw-only basis (right (cos, 0, −sin), down (0, −1, 0), forward (sin, 0, cos)).
template <typename T>
void Basis(T yaw, T pitch, T roll, T r[3], T d[3], T f[3]) {
  const T cy = std::cos(yaw), sy = std::sin(yaw);
  r[0] = cy, r[1] = 0, r[2] = -sy;
  d[0] = 0, d[1] = -1, d[2] = 0;
  f[0] = sy, f[1] = 0, f[2] = cy;
  if (pitch != 0) {
    const T cp = std::cos(pitch), sp = std::sin(pitch);
    for (int i = 0; i < 3; ++i) {
      const T fi = f[i] * cp + d[i] * sp, di = d[i] * cp - f[i] * sp;
      f[i] = fi, d[i] = di;
    }
  }
  if (roll != 0) {
    const T cr = std::cos(roll), sr = std::sin(roll);
    for (int i = 0; i < 3; ++i) {
      const T ri = r[i] * cr + d[i] * sr, di = d[i] * cr - r[i] * sr;
      r[i] = ri, d[i] = di;
    }
  }
}
}  // namespace

CameraBasis BasisOf(const CameraState& c) {
  float r[3], d[3], f[3];
  Basis<float>(c.yaw, c.pitch, c.roll, r, d, f);
  return {V(r[0], r[1], r[2]), V(d[0], d[1], d[2]), V(f[0], f[1], f[2])};
}

CameraState RightCamera(const CameraState& left, float baseline_m) {
  CameraState r = left;
  const CameraBasis b = BasisOf(left);  // the renderer's right axis
  r.x += baseline_m * b.right.x;
  r.y += baseline_m * b.right.y;
  r.z += baseline_m * b.right.z;
  return r;
}

kitti::Mat34 CameraToStreet(const CameraState& c) {
  double r[3], d[3], f[3];
  Basis<double>(c.yaw, c.pitch, c.roll, r, d, f);
  return {r[0], d[0], f[0], c.x, r[1], d[1], f[1], c.y, r[2], d[2], f[2], c.z};
}

void PlaceObjectsAt(const Scene& scene, float t, std::vector<Object>* out) {
  *out = scene.objects;
  if (!scene.has_movers) return;
  float ego_z = 0;
  if (!scene.trajectory.empty()) {
    const float tc = std::clamp(t, 0.0f, static_cast<float>(scene.trajectory.size() - 1));
    const size_t i = static_cast<size_t>(tc);
    const size_t j = std::min(i + 1, scene.trajectory.size() - 1);
    const float a = tc - static_cast<float>(i);
    ego_z = scene.trajectory[i].z * (1 - a) + scene.trajectory[j].z * a;
  }
  for (Object& o : *out) {
    if (o.vz == 0 && !o.follows) continue;
    const float dz = o.vz * t + (o.follows ? ego_z : 0.0f);
    o.center.z += dz;
    o.box.lo.z += dz;
    o.box.hi.z += dz;
  }
}

SceneOptions RoadPreset(SceneOptions o) {
  o.max_lanes_per_direction = 3;
  o.traffic = 1.0f;
  o.large_vehicle_share = 0.3f;
  o.open_side_prob = 0.45f;
  o.overpass_prob = 0.35f;
  o.camera_height_jitter = 0.15f;
  o.max_pitch_deg = 2.0f;
  o.max_roll_deg = 1.0f;
  o.randomize_appearance = true;
  return o;
}

std::vector<kitti::Mat34> TrajectoryPoses(const Scene& scene) {
  std::vector<kitti::Mat34> out;
  if (scene.trajectory.empty()) return out;
  const kitti::Mat34 inv0 = kitti::InverseRigid(CameraToStreet(scene.trajectory[0]));
  for (const auto& c : scene.trajectory) out.push_back(kitti::Compose(inv0, CameraToStreet(c)));
  return out;
}

}  // namespace scat::synth
