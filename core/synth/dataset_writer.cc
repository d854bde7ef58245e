#include "core/synth/dataset_writer.h"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "core/io/depth_png.h"
#include "core/io/file.h"
#include "core/io/image.h"
#include "core/kitti/calib.h"
#include "core/kitti/layout.h"
#include "core/kitti/poses.h"
#include "core/synth/renderer.h"

namespace scat::synth {
namespace {

nlohmann::json SceneRecord(const Scene& s, uint64_t seed, bool stereo) {
  nlohmann::json j;
  j["generator"] = "TinyCity";
  j["sequence_seed"] = seed;
  j["width"] = s.options.width;
  j["height"] = s.options.height;
  j["K"] = {{s.fx, 0, s.cx}, {0, s.fy, s.cy}, {0, 0, 1}};
  const CameraState& t0 = s.trajectory.front();
  j["lane_width_m"] = s.lane_w;
  j["parking_width_m"] = {s.park_w[0], s.park_w[1]};
  j["kerb_x_m"] = {s.edge_x[0], s.edge_x[1]};
  j["facade_x_m"] = {s.facade_x[0], s.facade_x[1]};
  j["kerb_height_m"] = s.kerb_h;
  j["buildings"] = {s.buildings[0].size(), s.buildings[1].size()};
  j["objects"] = s.objects.size();
  j["lanes"] = {s.lanes[0], s.lanes[1]};
  j["open_sides"] = {s.open[0], s.open[1]};
  size_t moving = 0, large = 0, bridges = 0;
  for (const Object& o : s.objects) {
    moving += o.vz != 0 || o.follows;
    large += o.kind == ObjectKind::kTruck || o.kind == ObjectKind::kBus;
    bridges += o.kind == ObjectKind::kBridge;
  }
  j["moving_vehicles"] = moving;
  j["trucks_and_buses"] = large;
  j["overpasses"] = bridges;
  j["camera_height_m"] = t0.y;
  j["camera_pitch_deg"] = t0.pitch * 180.0 / 3.14159265358979;
  j["camera_roll_deg"] = t0.roll * 180.0 / 3.14159265358979;
  if (s.options.randomize_appearance)
    j["appearance"] = {{"white_balance_rgb", {s.white_balance.x, s.white_balance.y, s.white_balance.z}},
                       {"exposure", s.exposure}, {"contrast", s.contrast}, {"vignette", s.vignette},
                       {"noise_sigma", s.noise_sigma}, {"blur_sigma_px", s.blur_sigma}};
  j["sun_direction_street"] = {s.sun_dir.x, s.sun_dir.y, s.sun_dir.z};
  j["sun_color"] = {s.sun_color.x, s.sun_color.y, s.sun_color.z};
  const auto& t = s.trajectory;
  j["path_length_m"] = t.back().z - t.front().z;
  j["mean_speed_m_per_frame"] = t.size() > 1 ? (t.back().z - t.front().z) / (t.size() - 1) : 0.0;
  j["max_depth_m"] = s.options.max_depth_m;
  j["depth_png"] = "uint16, metres x 256, 0 = no depth (sky or beyond max_depth_m)";
  j["poses"] = "poses.txt: per frame 12 floats, row-major 3x4 camera-to-world of image_02, world = frame 0 camera";
  j["cameras"] = stereo ? nlohmann::json{"image_02", "image_03"} : nlohmann::json{"image_02"};
  if (stereo) {
    j["stereo_baseline_m"] = kStereoBaselineM;
    j["image_03_pose"] = "pose of image_02 times [I | (baseline, 0, 0)]: same orientation, baseline along camera x";
  }
  return j;
}

std::string Timestamps(int frames) {
  std::string s;
  char buf[64];
  for (int i = 0; i < frames; ++i) {
    const long long ns = static_cast<long long>(i) * 100000000LL;  // 10 Hz, like KITTI
    std::snprintf(buf, sizeof(buf), "2000-01-01 00:%02lld:%02lld.%09lld\n", ns / 60000000000LL % 60,
                  ns / 1000000000LL % 60, ns % 1000000000LL);
    s += buf;
  }
  return s;
}

Status WriteCalibration(const TinyCityOptions& o, const Scene& s) {
  kitti::CamToCamCalibration cam;
  cam.calib_time = "01-Jan-2000 00:00:00";
  const int w = s.options.width, h = s.options.height;
  // 0/2 the left colour camera; 1/3 the right one, kStereoBaselineM to its right: KITTI's
  // P_rect_03 = [K | (-fx·b, 0, 0)ᵀ] in rectified camera-0 coordinates.
  for (int i = 0; i < 4; ++i)
    cam.cameras[i] = kitti::PinholeCamera(s.fx, s.fy, s.cx, s.cy, w, h, (i % 2) ? double{kStereoBaselineM} : 0.0);
  kitti::VeloToCamCalibration velo;  // velodyne axes (x fwd, y left, z up) -> camera axes
  velo.R = {0, -1, 0, 0, 0, -1, 1, 0, 0};
  velo.calib_time = cam.calib_time;
  RETURN_IF_ERROR(kitti::WriteCamToCam(kitti::CamToCamPath(o.output, o.date), cam));
  return kitti::WriteVeloToCam(kitti::VeloToCamPath(o.output, o.date), velo);
}

Status WriteSequence(const TinyCityOptions& o, const Scene& scene, const std::string& folder, uint64_t seed, int threads) {
  RETURN_IF_ERROR(kitti::WritePoses(kitti::PosesPath(o.output, folder), TrajectoryPoses(scene)));
  RETURN_IF_ERROR(WriteFileAtomic(o.output + "/" + folder + "/scene.json", SceneRecord(scene, seed, o.stereo).dump(2) + "\n"));
  const std::string sides = o.stereo ? "lr" : "l";
  for (char side : sides) {
    const std::string cam = "image_0" + std::to_string(kitti::CameraOfSide(side));
    RETURN_IF_ERROR(WriteFileAtomic(o.output + "/" + folder + "/" + cam + "/timestamps.txt", Timestamps(o.frames)));
    RETURN_IF_ERROR(MakeDirs(o.output + "/" + folder + "/" + cam + "/data"));
    RETURN_IF_ERROR(MakeDirs(o.output + "/" + folder + "/proj_depth/groundtruth/" + cam));
  }
  const Renderer renderer(&scene, RenderOptions{1});
  std::atomic<int> next{0};
  std::mutex mu;
  Status first_error;
  auto work = [&] {
    RenderedFrame r;  // reused: this worker's frames all have the same size
    for (int f; (f = next.fetch_add(1)) < o.frames;) {
      Status st;
      for (char side : sides) {
        const CameraState& left = scene.trajectory[f];
        renderer.RenderInto(side == 'r' ? RightCamera(left) : left, &r);
        st = WritePng(kitti::ImagePath(o.output, folder, f, side), r.bgr);
        if (st.ok()) st = WriteDepthPng(kitti::DepthGtPath(o.output, folder, f, side), r.depth);
        if (!st.ok()) break;
      }
      if (!st.ok()) {
        std::lock_guard<std::mutex> lock(mu);
        if (first_error.ok()) first_error = st;
        next = o.frames;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return first_error;
}
}  // namespace

uint64_t SequenceSeed(uint64_t seed, int index) {
  Rng r(seed ^ (0x9e3779b97f4a7c15ULL * static_cast<uint64_t>(index + 1)));
  r.Next();
  return r.Next();
}

void MakeSplits(const TinyCityOptions& o, const std::vector<std::string>& folders, TinyCitySummary* out) {
  const int n = static_cast<int>(folders.size());
  const int n_test = n >= 2 ? std::max(1, static_cast<int>(std::lround(n * o.test_fraction))) : 0;
  const int rest = n - n_test;
  const int n_val = rest >= 3 ? std::max(1, static_cast<int>(std::lround(n * o.val_fraction))) : 0;
  const int n_train = rest - n_val;
  for (int i = 0; i < n; ++i) {
    if (i >= n_train + n_val) {
      for (int f = 0; f < o.frames; ++f) out->test.push_back({folders[i], f, 'l'});
      continue;
    }
    for (int f = 1; f + 1 < o.frames; ++f) {
      const bool val = i >= n_train || (n_val == 0 && f % 10 == 5);
      for (char side : o.split_sides) (val ? out->val : out->train).push_back({folders[i], f, side});
    }
  }
}

StatusOr<TinyCitySummary> WriteTinyCity(const TinyCityOptions& o) {
  if (o.output.empty()) return InvalidArgumentError("output folder is required");
  if (o.sequences < 1 || o.sequences > 9999) return InvalidArgumentError("sequences must be 1..9999");
  if (o.frames < 3) return InvalidArgumentError("frames must be at least 3 (samples need both neighbours)");
  if (o.date.empty() || o.date.find('/') != std::string::npos) return InvalidArgumentError("bad date folder name");
  if (o.split_sides != "l" && o.split_sides != "lr") return InvalidArgumentError("split sides must be l or lr");
  if (o.split_sides == "lr" && !o.stereo) return InvalidArgumentError("split sides lr need the right camera (stereo)");
  SceneOptions so = o.scene;
  so.frames = o.frames;
  RETURN_IF_ERROR(ValidateSceneOptions(so));
  const int threads = o.threads > 0 ? o.threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));

  TinyCitySummary sum;
  for (int i = 0; i < o.sequences; ++i) {
    const uint64_t seed = SequenceSeed(o.seed, i);
    ASSIGN_OR_RETURN(Scene scene, GenerateScene(so, seed));
    if (i == 0) RETURN_IF_ERROR(WriteCalibration(o, scene));
    const std::string folder = kitti::DriveFolder(o.date, i + 1);
    const auto t0 = std::chrono::steady_clock::now();
    Status st = WriteSequence(o, scene, folder, seed, threads);
    if (!st.ok()) return st.WithContext(folder);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sum.render_seconds += secs;
    sum.frames_written += o.frames;
    sum.images_written += o.frames * (o.stereo ? 2 : 1);
    sum.folders.push_back(folder);
    spdlog::info("{}: {} frames{}, {:.1f} m, {:.0f} images/s", folder, o.frames, o.stereo ? " x 2 cameras" : "",
                 scene.trajectory.back().z - scene.trajectory.front().z,
                 o.frames * (o.stereo ? 2 : 1) / std::max(secs, 1e-9));
  }
  MakeSplits(o, sum.folders, &sum);
  RETURN_IF_ERROR(kitti::WriteSplitFile(o.output + "/splits/train_files.txt", sum.train));
  RETURN_IF_ERROR(kitti::WriteSplitFile(o.output + "/splits/val_files.txt", sum.val));
  RETURN_IF_ERROR(kitti::WriteSplitFile(o.output + "/splits/test_files.txt", sum.test));
  return sum;
}

}  // namespace scat::synth
