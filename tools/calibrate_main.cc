// scat-calibrate: camera calibration from chessboard photos.
//
//   scat-calibrate --images DIR_OR_GLOB --cols 9 --rows 6 [--square 1.0] --output camera.json
//                  [--intrinsics intrinsics.txt]
//
// --images is a folder (every png/jpg/bmp/ppm/tif in it) or a glob ("cal/*.jpg", quoted).
// Prints each view's reprojection RMS, the skipped photos with the reason and the overall
// RMS; writes the calibration JSON (scat-video-frames --calibration reads it) and, with
// --intrinsics, the calibrated K at the photos' size in the trainer's video intrinsics format
// (only right for frames used without undistortion; scat-video-frames writes the one for its
// frames). Exit 0 on success, 1 when the calibration or a write failed, 2 for bad arguments.
#include <CLI/CLI.hpp>
#include <glob.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>

#include "core/calib/chessboard.h"
#include "core/io/image.h"
#include "core/util/allocator.h"

namespace fs = std::filesystem;
using namespace scat;

namespace {
std::vector<std::string> ListImages(const std::string& pattern) {
  std::vector<std::string> paths;
  std::error_code ec;
  if (fs::is_directory(pattern, ec)) {
    for (const auto& e : fs::directory_iterator(pattern, ec))
      if (e.is_regular_file() && HasImageExtension(e.path().string())) paths.push_back(e.path().string());
  } else {
    glob_t g{};
    if (::glob(pattern.c_str(), 0, nullptr, &g) == 0) {
      for (size_t i = 0; i < g.gl_pathc; ++i) paths.emplace_back(g.gl_pathv[i]);
    }
    ::globfree(&g);
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}
}  // namespace

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  CLI::App app{"scat-calibrate: camera intrinsics and distortion from chessboard photos"};
  std::string images, output, intrinsics;
  ChessboardOptions opts;
  app.add_option("--images", images, "folder of chessboard photos, or a glob (quote it)")->required();
  app.add_option("--cols", opts.cols, "inner corners per row")->check(CLI::Range(2, 1000))->capture_default_str();
  app.add_option("--rows", opts.rows, "inner corners per column")->check(CLI::Range(2, 1000))->capture_default_str();
  app.add_option("--square", opts.square_size, "square side (unit of the extrinsics)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--output", output, "calibration JSON to write")->required();
  app.add_option("--intrinsics", intrinsics, "also write 'fx fy cx cy width height' (trainer format)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help is 0; CLI11's own codes (105, 106...) become 2
  }

  const std::vector<std::string> paths = ListImages(images);
  if (paths.empty()) {
    spdlog::error("no images match {}", images);
    return 2;
  }
  auto calib = CalibrateChessboard(paths, opts);
  if (!calib.ok()) {
    spdlog::error("calibration failed: {}", calib.status().ToString());
    return 1;
  }
  const CameraCalibration& c = *calib;
  for (size_t i = 0; i < c.used.size(); ++i) spdlog::info("view {}: rms {:.3f} px", c.used[i], c.per_view_rms_px[i]);
  for (const auto& s : c.skipped) spdlog::warn("skipped {}: {}", s.path, s.reason);
  const auto& K = c.K;
  const auto& d = c.distortion;
  spdlog::info("{} of {} view(s) used, {}x{}, rms {:.3f} px", c.used.size(), paths.size(), c.width, c.height, c.rms_px);
  spdlog::info("fx {:.2f} fy {:.2f} cx {:.2f} cy {:.2f}; k1 {:.5f} k2 {:.5f} p1 {:.5f} p2 {:.5f} k3 {:.5f}", K(0, 0),
               K(1, 1), K(0, 2), K(1, 2), d[0], d[1], d[2], d[3], d[4]);
  if (Status s = WriteCalibrationJson(output, c); !s.ok()) {
    spdlog::error("{}", s.ToString());
    return 1;
  }
  spdlog::info("wrote {}", output);
  if (!intrinsics.empty()) {
    if (Status s = WriteVideoIntrinsics(intrinsics, K(0, 0), K(1, 1), K(0, 2), K(1, 2), c.width, c.height); !s.ok()) {
      spdlog::error("{}", s.ToString());
      return 1;
    }
    spdlog::info("wrote {}", intrinsics);
  }
  return 0;
}
