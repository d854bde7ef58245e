#include "core/io/video_frames.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>

#include "core/io/file.h"
#include "core/io/image.h"

namespace scat {
namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr int kCacheVersion = 1;
const cv::Size kThumbnail(64, 36);

Status CheckOptions(const VideoFrameOptions& o) {
  if (!(o.crop_bottom_fraction >= 0 && o.crop_bottom_fraction < 0.5)) {
    return InvalidArgumentError(fmt::format("crop_bottom_fraction must be in [0, 0.5), got {}", o.crop_bottom_fraction));
  }
  if (o.width < 0 || o.height < 0 || (o.width == 0) != (o.height == 0)) {
    return InvalidArgumentError(fmt::format("output size must be 0x0 (keep) or both positive, got {}x{}", o.width, o.height));
  }
  if (o.every_nth < 1) return InvalidArgumentError(fmt::format("every_nth must be >= 1, got {}", o.every_nth));
  if (!(o.min_motion >= 0)) return InvalidArgumentError(fmt::format("min_motion must be >= 0, got {}", o.min_motion));
  if (o.max_frames < 0) return InvalidArgumentError(fmt::format("max_frames must be >= 0, got {}", o.max_frames));
  if (!o.calibration && !o.intrinsics) {
    return InvalidArgumentError(
        "no camera calibration (and no explicit normalised intrinsics fx fy cx cy): the frames' intrinsics "
        "would be unknown");
  }
  if (o.intrinsics && !(o.intrinsics->fx > 0 && o.intrinsics->fy > 0)) {
    return InvalidArgumentError("intrinsics fx and fy must be > 0");
  }
  return Status::Ok();
}

// Everything that changes the written frames: the cache key.
json OptionsJson(const VideoFrameOptions& o) {
  json j = {{"crop_bottom_fraction", o.crop_bottom_fraction}, {"width", o.width},       {"height", o.height},
            {"min_motion", o.min_motion},                     {"every_nth", o.every_nth}, {"max_frames", o.max_frames}};
  if (o.calibration) {
    const cv::Matx33d& K = o.calibration->K;
    j["calibration"] = {{"K", std::vector<double>(K.val, K.val + 9)},
                        {"distortion", o.calibration->distortion},
                        {"width", o.calibration->width},
                        {"height", o.calibration->height}};
  } else {
    const NormalizedIntrinsics& n = *o.intrinsics;
    j["intrinsics"] = {n.fx, n.fy, n.cx, n.cy};
  }
  return j;
}

json StatsJson(const VideoFrameStats& s) {
  return {{"decoded", s.decoded}, {"written", s.written},         {"skipped_static", s.skipped_static},
          {"skipped_every_nth", s.skipped_every_nth},            {"fps", s.fps},
          {"video_width", s.video_width}, {"video_height", s.video_height}, {"width", s.width},
          {"height", s.height}, {"fx", s.fx}, {"fy", s.fy}, {"cx", s.cx}, {"cy", s.cy},
          {"calibration_scale", s.calibration_scale}};
}

VideoFrameStats StatsFromJson(const json& j) {
  VideoFrameStats s;
  s.decoded = j.at("decoded").get<int>();
  s.written = j.at("written").get<int>();
  s.skipped_static = j.at("skipped_static").get<int>();
  s.skipped_every_nth = j.at("skipped_every_nth").get<int>();
  s.fps = j.at("fps").get<double>();
  s.video_width = j.at("video_width").get<int>();
  s.video_height = j.at("video_height").get<int>();
  s.width = j.at("width").get<int>();
  s.height = j.at("height").get<int>();
  s.fx = j.at("fx").get<double>();
  s.fy = j.at("fy").get<double>();
  s.cx = j.at("cx").get<double>();
  s.cy = j.at("cy").get<double>();
  s.calibration_scale = j.at("calibration_scale").get<double>();
  return s;
}

// The video as the cache knows it: absolute path, size and modification time.
json VideoIdentity(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto mtime = fs::last_write_time(path, ec).time_since_epoch().count();
  return {{"path", fs::absolute(path, ec).lexically_normal().string()},
          {"size", static_cast<uint64_t>(size)},
          {"mtime", static_cast<int64_t>(mtime)}};
}

std::string FramePath(const std::string& folder, int index) { return fmt::format("{}/{:06d}.png", folder, index); }

// The stats of a complete earlier extraction of the same video with the same options.
std::optional<VideoFrameStats> CachedStats(const std::string& folder, const json& key) {
  auto text = ReadFile(folder + "/extraction.json");
  if (!text.ok()) return std::nullopt;
  json j = json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object() || j.value("version", 0) != kCacheVersion) return std::nullopt;
  if (j.value("video", json()) != key.at("video") || j.value("options", json()) != key.at("options")) return std::nullopt;
  VideoFrameStats s;
  try {
    s = StatsFromJson(j.at("stats"));
  } catch (const json::exception&) {
    return std::nullopt;
  }
  std::error_code ec;
  if (!fs::exists(folder + "/intrinsics.txt", ec)) return std::nullopt;
  for (int i = 0; i < s.written; ++i)
    if (!fs::exists(FramePath(folder, i), ec)) return std::nullopt;
  s.from_cache = true;
  return s;
}

// Numbered frames from an earlier, longer extraction (the trainer would read every image).
Status RemoveFramesFrom(const std::string& folder, int first) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() != 10 || name.substr(6) != ".png" ||
        name.find_first_not_of("0123456789") != 6 || std::stoi(name.substr(0, 6)) < first) {
      continue;
    }
    fs::remove(e.path(), ec);
    if (ec) return InternalError("cannot remove stale frame " + e.path().string() + ": " + ec.message());
  }
  if (ec) return InternalError("cannot list " + folder + ": " + ec.message());
  return Status::Ok();
}

// What happens to every decoded frame, fixed by the first one's size.
struct FramePipeline {
  cv::Mat map1, map2;  // undistortion maps; empty without a calibration
  double calibration_scale = 1;
  int keep_rows = 0;   // rows left after the bottom crop
  cv::Size out_size;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // of the output frames

  cv::Mat Apply(const cv::Mat& frame) const {
    cv::Mat undistorted = frame;
    if (!map1.empty()) cv::remap(frame, undistorted, map1, map2, cv::INTER_LINEAR);
    cv::Mat cropped = undistorted.rowRange(0, keep_rows);
    if (cropped.size() == out_size) return cropped.clone();
    cv::Mat resized;
    cv::resize(cropped, resized, out_size, 0, 0, cv::INTER_AREA);
    return resized;
  }
};

StatusOr<FramePipeline> MakePipeline(const VideoFrameOptions& o, cv::Size size) {
  FramePipeline p;
  if (o.calibration) {
    const CameraCalibration& c = *o.calibration;
    const double sx = static_cast<double>(size.width) / c.width, sy = static_cast<double>(size.height) / c.height;
    if (std::abs(sx - sy) > 0.01 * sx) {
      return InvalidArgumentError(fmt::format("calibration is for {}x{}, the video is {}x{} (another aspect ratio)",
                                              c.width, c.height, size.width, size.height));
    }
    p.calibration_scale = sx;
    const cv::Matx33d K = cv::Matx33d::diag(cv::Vec3d(sx, sy, 1.0)) * c.K;
    cv::Mat new_K = cv::getOptimalNewCameraMatrix(K, c.distortion, size, /*alpha=*/0, size);
    cv::initUndistortRectifyMap(K, c.distortion, cv::Mat(), new_K, size, CV_16SC2, p.map1, p.map2);
    p.fx = new_K.at<double>(0, 0);
    p.fy = new_K.at<double>(1, 1);
    p.cx = new_K.at<double>(0, 2);
    p.cy = new_K.at<double>(1, 2);
  } else {
    const NormalizedIntrinsics& n = *o.intrinsics;
    p.fx = n.fx * size.width;
    p.fy = n.fy * size.height;
    p.cx = n.cx * size.width;
    p.cy = n.cy * size.height;
  }
  // Cutting rows off the bottom keeps the pixel origin, so only the height changes.
  p.keep_rows = size.height - static_cast<int>(std::lround(o.crop_bottom_fraction * size.height));
  p.out_size = o.width > 0 ? cv::Size(o.width, o.height) : cv::Size(size.width, p.keep_rows);
  const double sx = static_cast<double>(p.out_size.width) / size.width;
  const double sy = static_cast<double>(p.out_size.height) / p.keep_rows;
  p.fx *= sx;
  p.cx *= sx;
  p.fy *= sy;
  p.cy *= sy;
  return p;
}

cv::Mat Thumbnail(const cv::Mat& frame) {
  cv::Mat small, grey;
  cv::resize(frame, small, kThumbnail, 0, 0, cv::INTER_AREA);
  cv::cvtColor(small, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

StatusOr<VideoFrameStats> Extract(const std::string& video_path, const std::string& out, const VideoFrameOptions& o,
                                  const json& key) {
  // FFmpeg first: CAP_ANY would also try GStreamer and image sequences, noisily.
  cv::VideoCapture cap(video_path, cv::CAP_FFMPEG);
  if (!cap.isOpened()) cap.open(video_path, cv::CAP_ANY);
  if (!cap.isOpened()) return InvalidArgumentError("OpenCV cannot open video " + video_path);
  RETURN_IF_ERROR(MakeDirs(out));
  std::error_code ec;
  fs::remove(out + "/extraction.json", ec);
  VideoFrameStats s;
  s.fps = cap.get(cv::CAP_PROP_FPS);
  std::optional<FramePipeline> pipeline;
  cv::Mat frame, last_kept;
  while ((o.max_frames == 0 || s.written < o.max_frames) && cap.read(frame) && !frame.empty()) {
    ++s.decoded;
    if (!pipeline) {
      s.video_width = frame.cols;
      s.video_height = frame.rows;
      ASSIGN_OR_RETURN(pipeline, MakePipeline(o, frame.size()));
    } else if (frame.cols != s.video_width || frame.rows != s.video_height) {
      return InvalidArgumentError(fmt::format("{}: frame {} is {}x{}, the first was {}x{}", video_path, s.decoded,
                                              frame.cols, frame.rows, s.video_width, s.video_height));
    }
    if ((s.decoded - 1) % o.every_nth != 0) {
      ++s.skipped_every_nth;
      continue;
    }
    cv::Mat image = pipeline->Apply(frame);
    cv::Mat thumb = Thumbnail(image);
    if (!last_kept.empty()) {
      cv::Mat diff;
      cv::absdiff(thumb, last_kept, diff);
      if (cv::mean(diff)[0] < o.min_motion) {
        ++s.skipped_static;
        continue;
      }
    }
    last_kept = thumb;
    RETURN_IF_ERROR(WritePng(FramePath(out, s.written), image));
    ++s.written;
  }
  if (s.decoded == 0) return InvalidArgumentError("OpenCV decodes no frame of video " + video_path);
  s.width = pipeline->out_size.width;
  s.height = pipeline->out_size.height;
  s.fx = pipeline->fx;
  s.fy = pipeline->fy;
  s.cx = pipeline->cx;
  s.cy = pipeline->cy;
  s.calibration_scale = pipeline->calibration_scale;
  RETURN_IF_ERROR(RemoveFramesFrom(out, s.written));
  RETURN_IF_ERROR(WriteVideoIntrinsics(out + "/intrinsics.txt", s.fx, s.fy, s.cx, s.cy, s.width, s.height));
  json record = key;
  record["format"] = "scatdepth-video-frames";
  record["version"] = kCacheVersion;
  record["stats"] = StatsJson(s);
  RETURN_IF_ERROR(WriteFileAtomic(out + "/extraction.json", record.dump(2) + "\n"));
  return s;
}
}  // namespace

StatusOr<VideoFrameStats> ExtractVideoFrames(const std::string& video_path, const std::string& out_folder,
                                             const VideoFrameOptions& options) {
  RETURN_IF_ERROR(CheckOptions(options));
  std::error_code ec;
  if (!fs::exists(video_path, ec)) return NotFoundError("no such video: " + video_path);
  if (!fs::is_regular_file(video_path, ec)) return InvalidArgumentError("not a video file: " + video_path);
  const json key = {{"video", VideoIdentity(video_path)}, {"options", OptionsJson(options)}};
  if (auto cached = CachedStats(out_folder, key)) return *cached;
  try {
    return Extract(video_path, out_folder, options, key);
  } catch (const cv::Exception& e) {
    return InternalError("OpenCV failed on video " + video_path + ": " + e.what());
  }
}

}  // namespace scat
