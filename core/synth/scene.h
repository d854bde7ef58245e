// TinyCity's world: one procedurally generated street, its textures, sun and sky, and the
// camera trajectory that drives down it. GenerateScene() draws everything from a seed; the
// same options and seed give the same scene on every run.
//
// Street frame (all geometry here): x across the street (right of the driving direction
// positive), y up, z along the street; the road surface is y = 0, the road's centre line
// x = 0. The camera rides in the right-hand lane at `camera_height`. Camera poses that leave
// this module are converted to the KITTI camera convention (x right, y down, z forward).
//
// Ownership: a Scene owns its textures and objects; it is immutable after generation and
// safe to share between rendering threads.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/kitti/calib.h"
#include "core/synth/math.h"
#include "core/synth/texture.h"
#include "core/util/status.h"

namespace scat::synth {

// Generator parameters. Ranges are drawn uniformly per sequence.
struct SceneOptions {
  // Image size in pixels. Default: 640 x 192 (Monodepth2's KITTI resolution).
  int width = 640;
  int height = 192;
  // Normalised intrinsics (× width / height). Default: Monodepth2's KITTI K, fx 0.58,
  // fy 1.92, cx 0.5, cy 0.5.
  double fx = 0.58, fy = 1.92, cx = 0.5, cy = 0.5;
  // Frames the trajectory must cover (the street is built long enough). Default: 100.
  int frames = 100;
  // Camera height above the road, metres. Default: 1.65 (KITTI's camera).
  float camera_height = 1.65f;
  // Range of the camera speed, metres per frame (one base speed per sequence, ±15 % slow
  // variation along it). Default: 0.3 .. 1.5.
  float min_speed = 0.3f, max_speed = 1.5f;
  // Largest yaw of the gentle sway inside the lane, degrees. Default: 3.
  float max_yaw_deg = 3.0f;
  // Driving-lane width range (one lane each way), metres. Default: 2.8 .. 3.6.
  float min_lane_width = 2.8f, max_lane_width = 3.6f;
  // Pavement width range, metres. Default: 1.8 .. 4.5.
  float min_pavement_width = 1.8f, max_pavement_width = 4.5f;
  // Façade height range, metres. Default: 7 .. 24.
  float min_facade_height = 7.0f, max_facade_height = 24.0f;
  // Multiplier on the density of parked cars, trees, poles and bushes; 0 = an empty
  // street. Default: 1.
  float object_density = 1.0f;
  // Build façades; false leaves the road and pavements on an open plain. Default: true.
  bool buildings = true;
  // Yaw sway on; false drives dead straight along the lane centre. Default: true.
  bool sway = true;
  // Street length built beyond the last camera position, metres. Default: 300.
  float lookahead_m = 300.0f;
  // Depths beyond this are written as 0 (no depth), like sky; must stay below the uint16
  // PNG limit of 255.99 m. Default: 250.
  float max_depth_m = 250.0f;
};

enum class Surface : uint8_t {
  kSky = 0, kRoad, kKerb, kPavement, kFacade, kSideWall, kCarBody, kCarGlass, kWheel, kTrunk, kFoliage, kPole,
};

enum class ObjectKind : uint8_t { kCar, kTree, kPole, kBush };

struct Aabb {
  Vec3 lo, hi;
};

// A placed object; `center` is the middle of its footprint on the ground (y = base).
struct Object {
  ObjectKind kind = ObjectKind::kCar;
  Aabb box;
  Vec3 center;
  Vec3 color;        // car paint / foliage tint
  float length = 0;  // car: along z; tree: canopy radius; pole: height; bush: radius
  float width = 0;   // car: along x; tree: canopy centre height; pole: radius
  float height = 0;  // car: body-top height; tree: trunk radius
  uint32_t seed = 0;
};

// One building on one side of the street, façade in the plane x = Scene::facade_x[side].
struct Building {
  float z0 = 0, z1 = 0, height = 0;
  int material = 0;  // 0 brick, 1 plaster
  Vec3 tint;
  float ground_floor_h = 4, floor_h = 3, win_w = 1.2f, win_h = 1.5f, win_spacing = 2.8f;
  Vec3 frame_color;
  uint32_t seed = 0;
  // Derived from the fields above by GenerateScene (per-building constants of the façade
  // layout, so shading does not recompute them per pixel): texture patch offset, ground-
  // floor bays and their width, upper-floor window columns and the margin beside them.
  float patch_u = 0, bay_w = 0, win_margin = 0;
  int bays = 1, win_cols = 0;
};

// Camera position on the trajectory, street frame.
struct CameraState {
  float x = 0, y = 0, z = 0;
  float yaw = 0;  // radians, positive turns towards +x
};

struct Scene {
  SceneOptions options;
  uint64_t seed = 0;
  // Intrinsics in pixels.
  double fx = 0, fy = 0, cx = 0, cy = 0;

  // Road cross-section: lanes [-lane_w, lane_w], parking strips beyond, kerbs at
  // edge_x[0] < 0 < edge_x[1], pavements to the façades at facade_x[0] < 0 < facade_x[1].
  float lane_w = 3, park_w[2] = {0, 0}, edge_x[2] = {-3, 3}, facade_x[2] = {-6, 6};
  float kerb_h = 0.13f, block_depth = 12.0f, dash_len = 3.0f, dash_gap = 6.0f;
  float z_min = -40, z_max = 400;
  std::array<std::vector<Building>, 2> buildings;  // sorted by z, contiguous over [z_min, z_max)
  std::array<std::vector<uint16_t>, 2> building_lut;  // 2 m bins -> first building index
  float max_building_h = 0;
  std::vector<Object> objects;

  // Light, street frame; sun points towards the sun (y > 0).
  Vec3 sun_dir, sun_color, sky_ambient, ground_bounce, sky_zenith, sky_horizon, haze_color;
  float exposure = 1.0f;
  uint32_t noise_seed = 0;

  // Textures are baked once per process and shared (SharedTextures()); scenes vary them by
  // gain, tint and offset.
  const Texture *asphalt = nullptr, *paving = nullptr, *brick = nullptr, *plaster = nullptr, *foliage = nullptr,
                *clouds = nullptr;
  float asphalt_gain = 1, tex_offset = 0;
  Vec3 paving_tint = V(1, 1, 1);

  std::vector<CameraState> trajectory;  // one per frame

  // Index of the building on `side` covering z, or -1.
  int FindBuilding(int side, float z) const {
    if (z < z_min || z >= z_max) return -1;
    const auto& b = buildings[side];
    if (b.empty()) return -1;
    size_t i = building_lut[side][static_cast<size_t>((z - z_min) * 0.5f)];
    while (i + 1 < b.size() && b[i].z1 <= z) ++i;
    return static_cast<int>(i);
  }
};

// INVALID_ARGUMENT for inconsistent options (sizes, ranges, max depth ≥ 256 m).
Status ValidateSceneOptions(const SceneOptions& o);
StatusOr<Scene> GenerateScene(const SceneOptions& options, uint64_t seed);

// KITTI's stereo baseline: the right colour camera (image_03) sits this far to the right of
// the left one (image_02), same orientation and intrinsics.
inline constexpr float kStereoBaselineM = 0.54f;

// The right camera of the stereo pair whose left camera is `left`: moved `baseline_m` along
// the left camera's x axis (right), same height and yaw.
CameraState RightCamera(const CameraState& left, float baseline_m = kStereoBaselineM);

// Camera-to-street rigid transform of a camera state, with KITTI camera axes: columns are
// the street-frame images of camera x (right), y (down), z (forward); last column the centre.
kitti::Mat34 CameraToStreet(const CameraState& c);
// KITTI-odometry poses: camera-to-world per frame, world = frame 0's camera.
std::vector<kitti::Mat34> TrajectoryPoses(const Scene& scene);

}  // namespace scat::synth
