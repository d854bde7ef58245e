// scat-synth: writes a TinyCity dataset (procedural driving video with exact depth and
// poses) in the KITTI raw layout, with Monodepth2 split files.
//
//   scat-synth --output DIR --sequences N --frames F --width W --height H --seed S
//
// Layout and file formats: docs/tinycity.md. Exit 0 on success, 1 when writing failed,
// 2 for bad arguments.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "core/synth/dataset_writer.h"
#include "core/synth/photo_texture.h"
#include "core/util/allocator.h"

using namespace scat;

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  CLI::App app{"scat-synth: TinyCity, a synthetic street dataset in the KITTI raw layout"};
  synth::TinyCityOptions o;
  synth::SceneOptions& s = o.scene;
  app.add_option("--output", o.output, "dataset root (created)")->required();
  app.add_option("--sequences", o.sequences, "number of drives")->capture_default_str()->check(CLI::Range(1, 9999));
  app.add_option("--frames", o.frames, "frames per drive (>= 3)")->capture_default_str()->check(CLI::Range(3, 1000000));
  app.add_option("--width", s.width, "image width")->capture_default_str()->check(CLI::Range(4, 8192));
  app.add_option("--height", s.height, "image height")->capture_default_str()->check(CLI::Range(4, 8192));
  app.add_option("--seed", o.seed, "master seed")->capture_default_str();
  app.add_option("--date", o.date, "the <date> folder name")->capture_default_str();
  app.add_option("--fx", s.fx, "focal length / width")->capture_default_str();
  app.add_option("--fy", s.fy, "focal length / height")->capture_default_str();
  app.add_option("--cx", s.cx, "principal point x / width")->capture_default_str();
  app.add_option("--cy", s.cy, "principal point y / height")->capture_default_str();
  app.add_option("--camera-height", s.camera_height, "camera height above the road, m")->capture_default_str();
  app.add_option("--min-speed", s.min_speed, "slowest camera speed, m/frame")->capture_default_str();
  app.add_option("--max-speed", s.max_speed, "fastest camera speed, m/frame")->capture_default_str();
  app.add_option("--max-yaw", s.max_yaw_deg, "largest sway yaw, degrees")->capture_default_str();
  app.add_option("--density", s.object_density, "object density multiplier (0 = empty street)")->capture_default_str();
  app.add_option("--max-depth", s.max_depth_m, "depths beyond this are written as 0, m")->capture_default_str();
  app.add_option("--test-fraction", o.test_fraction, "share of drives held out for test")->capture_default_str();
  app.add_option("--val-fraction", o.val_fraction, "share of drives held out for validation")->capture_default_str();
  app.add_option("--threads", o.threads, "worker threads (0 = all cores)")->capture_default_str();
  app.add_flag("--stereo,!--no-stereo", o.stereo,
               "also render the right camera (image_03, 0.54 m baseline); --no-stereo: image_02 only")
      ->capture_default_str();
  app.add_option("--split-sides", o.split_sides, "sides in train/val split files: l, or lr (needs --stereo)")
      ->capture_default_str()
      ->check(CLI::IsMember({"l", "lr"}));
  std::string preset = "street";
  app.add_option("--preset", preset,
                 "street: the classic street canyon, static world; road: KITTI-like roads (1-3 lanes each way, "
                 "moving traffic with trucks and buses, open roadsides, overpasses, camera mounting and "
                 "appearance randomised per drive)")
      ->capture_default_str()
      ->check(CLI::IsMember({"street", "road"}));
  float traffic = -1;
  auto* traffic_opt = app.add_option("--traffic", traffic,
                                     "moving-traffic multiplier (0 = static world; default 0 for street, 1 for road)");
  std::string photo_dir;
  float photo_prob = 0.5f;
  synth::PhotoTextureOptions photo_options;
  app.add_option("--photo-textures", photo_dir,
                 "folder of real photographs (.png/.jpg, searched recursively): each drive's materials are swapped "
                 "at random for tiles cropped from them (domain randomisation; never use the frames you evaluate on)");
  app.add_option("--photo-texture-prob", photo_prob, "probability per material and drive of a photo tile")
      ->capture_default_str()
      ->check(CLI::Range(0.0f, 1.0f));
  app.add_option("--photo-crops", photo_options.crops_per_image, "tiles cropped from each photograph")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  CLI11_PARSE(app, argc, argv);
  if (preset == "road") s = synth::RoadPreset(s);
  if (traffic_opt->count() > 0) s.traffic = traffic;
  if (!photo_dir.empty()) {
    auto paths = synth::ListPhotos(photo_dir);
    if (!paths.ok()) {
      spdlog::error("{}", paths.status().ToString());
      return 2;
    }
    auto tiles = synth::MakePhotoTextures(*paths, photo_options, static_cast<uint32_t>(o.seed));
    if (!tiles.ok()) {
      spdlog::error("{}", tiles.status().ToString());
      return 2;
    }
    spdlog::info("{} photo tiles from {} photographs under {}", tiles->size(),
                 std::min<size_t>(paths->size(), photo_options.max_images), photo_dir);
    s.photo_textures = std::make_shared<const std::vector<synth::Texture>>(std::move(*tiles));
    s.photo_texture_prob = photo_prob;
  }

  auto r = synth::WriteTinyCity(o);
  if (!r.ok()) {
    spdlog::error("{}", r.status().ToString());
    return r.status().code() == StatusCode::kInvalidArgument ? 2 : 1;
  }
  spdlog::info("{} frames ({} images) in {} drives written to {} ({:.0f} images/s rendered+encoded+written); splits: {} "
               "train, {} val, {} test",
               r->frames_written, r->images_written, r->folders.size(), o.output,
               r->images_written / std::max(r->render_seconds, 1e-9),
               r->train.size(), r->val.size(), r->test.size());
  return 0;
}
