// scat-video-frames: a folder of training frames from a video of one's own camera.
//
//   scat-video-frames --video FILE (--calibration camera.json | --intrinsics fx,fy,cx,cy)
//                     --output DIR [--crop-bottom 0.08] [--width 640 --height 192]
//                     [--min-motion 2] [--every 1] [--max-frames 0]
//
// Undistorts with the calibration (scat-calibrate), cuts the hood off, resizes, drops
// standstill and writes DIR/000000.png ... with DIR/intrinsics.txt, ready for
// `scat-train --set data.source=video --data DIR`. Without a calibration, --intrinsics gives
// the camera normalised by the video's width (fx, cx) and height (fy, cy), and frames are not
// undistorted. A second run with the same video and options reuses the folder. Prints the
// stats. Exit 0 on success, 1 when the extraction failed, 2 for bad arguments (missing
// video, unreadable calibration).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "core/calib/chessboard.h"
#include "core/io/video_frames.h"
#include "core/util/allocator.h"

using namespace scat;

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  CLI::App app{"scat-video-frames: training frames and intrinsics from a video"};
  std::string video, calibration, output;
  std::vector<double> intrinsics;
  VideoFrameOptions opts;
  app.add_option("--video", video, "video file (whatever OpenCV's FFmpeg backend decodes)")->required();
  auto* calib_opt = app.add_option("--calibration", calibration, "camera.json from scat-calibrate");
  app.add_option("--intrinsics", intrinsics, "without calibration: fx,fy,cx,cy normalised by width/height")
      ->delimiter(',')
      ->expected(4)
      ->excludes(calib_opt);
  app.add_option("--output", output, "output folder (created; reused when up to date)")->required();
  app.add_option("--crop-bottom", opts.crop_bottom_fraction, "fraction of rows cut off the bottom (hood)")
      ->check(CLI::Range(0.0, 0.4999))
      ->capture_default_str();
  app.add_option("--width", opts.width, "output width (0 = keep; with --height)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--height", opts.height, "output height (0 = keep; with --width)")->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--min-motion", opts.min_motion, "skip frames whose thumbnail changed less (grey levels)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--every", opts.every_nth, "keep only every n-th decoded frame")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--max-frames", opts.max_frames, "stop after this many written frames (0 = all)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help is 0; CLI11's own codes (105, 106...) become 2
  }

  if (!calibration.empty()) {
    auto c = ReadCalibrationJson(calibration);
    if (!c.ok()) {
      spdlog::error("{}", c.status().ToString());
      return 2;
    }
    opts.calibration = *c;
  } else if (intrinsics.size() == 4) {
    opts.intrinsics = NormalizedIntrinsics{intrinsics[0], intrinsics[1], intrinsics[2], intrinsics[3]};
  } else {
    spdlog::error("give --calibration camera.json (scat-calibrate) or --intrinsics fx,fy,cx,cy");
    return 2;
  }
  if ((opts.width == 0) != (opts.height == 0)) {
    spdlog::error("--width and --height go together");
    return 2;
  }
  auto stats = ExtractVideoFrames(video, output, opts);
  if (!stats.ok()) {
    spdlog::error("{}", stats.status().ToString());
    return stats.status().code() == StatusCode::kNotFound ? 2 : 1;
  }
  const VideoFrameStats& s = *stats;
  if (s.from_cache) spdlog::info("{} is up to date (same video and options): nothing decoded", output);
  spdlog::info("{}: {}x{} at {:.2f} fps, {} frame(s) decoded{}", video, s.video_width, s.video_height, s.fps,
               s.decoded, s.from_cache ? " (by the earlier run)" : "");
  if (s.calibration_scale != 1) {
    spdlog::warn("the calibration is for another size: K scaled by {:.4f} (right only for the same camera)",
                 s.calibration_scale);
  }
  spdlog::info("written {} at {}x{}; skipped {} standing still, {} by --every", s.written, s.width, s.height,
               s.skipped_static, s.skipped_every_nth);
  spdlog::info("intrinsics fx {:.2f} fy {:.2f} cx {:.2f} cy {:.2f} (px)", s.fx, s.fy, s.cx, s.cy);
  spdlog::info("train on it: scat-train --set data.source=video --data {}", output);
  return 0;
}
