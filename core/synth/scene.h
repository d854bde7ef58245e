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
#include <memory>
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

  // --- Road variety (all off by default: the defaults above render the classic TinyCity
  // street, draw for draw, so older datasets and tests are unchanged). RoadPreset() turns
  // them on for KITTI-like roads.
  // Driving lanes in each direction, drawn 1 .. this per drive; the camera rides in one of
  // the lanes of its own direction. Default: 1.
  int max_lanes_per_direction = 1;
  // Multiplier on moving traffic: vehicles in the camera's lane ahead of it (from 2 m),
  // beside it in the neighbouring lanes, and oncoming; a `large_vehicle_share` of them are
  // trucks and buses. 0 = a static world (Monodepth2's assumption). Default: 0.
  float traffic = 0.0f;
  // Share of trucks and buses among the moving vehicles. Default: 0.3.
  float large_vehicle_share = 0.3f;
  // Probability per side of an open roadside (no buildings: grass or a parking area,
  // hedges, fences, rows of trees further out). Default: 0.
  float open_side_prob = 0.0f;
  // Probability per drive of overpasses (bridges crossing the road on pillars). Default: 0.
  float overpass_prob = 0.0f;
  // Per-drive camera mounting: height = camera_height ± this (metres), a pitch and a roll of
  // up to these many degrees, with a slow pitch oscillation of a tenth of it. Default: 0.
  float camera_height_jitter = 0.0f, max_pitch_deg = 0.0f, max_roll_deg = 0.0f;
  // Per-drive camera appearance: white balance, exposure, contrast, vignetting, sensor
  // noise and lens blur. Default: false.
  bool randomize_appearance = false;
  // Photo textures (core/synth/photo_texture.h): tiles made from real photographs. Each of a
  // drive's materials (asphalt, paving and kerbs, brick, plaster, foliage and grass, vehicle
  // paint and cargo) is swapped for a random tile with this probability, drawn per drive
  // from its own generator, so geometry, depth and poses are those of the same seed without
  // photo textures. Default: no tiles, probability 0 (not in RoadPreset).
  std::shared_ptr<const std::vector<Texture>> photo_textures;
  float photo_texture_prob = 0.0f;
};

// The options with every road-variety knob on (multi-lane roads, traffic, open roadsides,
// overpasses, camera mounting and appearance randomised): roads built like KITTI's.
SceneOptions RoadPreset(SceneOptions base);

enum class Surface : uint8_t {
  kSky = 0, kRoad, kKerb, kPavement, kFacade, kSideWall, kCarBody, kCarGlass, kWheel, kTrunk, kFoliage, kPole,
  kGrass, kConcrete, kCargo,
};

// kTruck: a cab and a cargo box (or tank); kBus: one long body with a window band; kBridge:
// an overpass deck; kPillar: its supports; kHedge: a box of foliage; kFence: a panel.
enum class ObjectKind : uint8_t { kCar, kTree, kPole, kBush, kTruck, kBus, kBridge, kPillar, kHedge, kFence };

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
  float height = 0;  // car: body-top height; tree: trunk radius; truck: cab height
  uint32_t seed = 0;
  // Moving vehicles: the position at frame time t is the one above shifted along z by
  // vz·t, plus the camera's own z(t) when `follows` (traffic moving with the camera).
  float vz = 0;
  bool follows = false;
  int8_t heading = 1;  // +1 drives towards +z, −1 oncoming
  Vec3 color2;         // truck cargo / bus roof colour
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
  float yaw = 0;    // radians, positive turns towards +x
  float pitch = 0;  // radians, positive looks down
  float roll = 0;   // radians, positive turns the image clockwise (camera x towards down)
  float time = 0;   // frame time: where moving objects are
};

// The camera's axes in the street frame (KITTI axes: x right, y down, z forward).
struct CameraBasis {
  Vec3 right, down, forward;
};
CameraBasis BasisOf(const CameraState& c);

struct Scene {
  SceneOptions options;
  uint64_t seed = 0;
  // Intrinsics in pixels.
  double fx = 0, fy = 0, cx = 0, cy = 0;

  // Road cross-section: lanes [-lane_w, lane_w], parking strips beyond, kerbs at
  // edge_x[0] < 0 < edge_x[1], pavements to the façades at facade_x[0] < 0 < facade_x[1].
  float lane_w = 3, park_w[2] = {0, 0}, edge_x[2] = {-3, 3}, facade_x[2] = {-6, 6};
  // Lanes left (oncoming) and right of the centre line; side s's driving lanes span
  // |x| < lanes[s]·lane_w. open[s]: no buildings on that side (grass beyond facade_x).
  int lanes[2] = {1, 1};
  bool open[2] = {false, false};
  float grass_tint_mix = 0;  // 0 green .. 1 dry
  // Whether any object moves (the renderer then places objects per frame).
  bool has_movers = false;
  // Camera appearance (randomize_appearance): per-channel gains (RGB), vignetting strength
  // (brightness × (1 − v·r²), r = 1 at the corners), sensor noise σ (of 255), blur σ (px),
  // contrast (around mid-grey).
  Vec3 white_balance = V(1, 1, 1);
  float vignette = 0, noise_sigma = 0, blur_sigma = 0, contrast = 1;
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
  // A photo tile for vehicle bodies and cargo boxes (photo_texture_prob), or null: paint.
  const Texture* vehicle_photo = nullptr;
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

// The scene's objects placed at frame time t (moving ones shifted), for rendering frame t;
// `out` is overwritten. Static scenes need no copy: RenderInto uses the scene as is.
void PlaceObjectsAt(const Scene& scene, float t, std::vector<Object>* out);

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
