#include "core/calib/chessboard.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <map>
#include <utility>

#include "core/io/file.h"
#include "core/io/image.h"

namespace scat {
namespace {
using json = nlohmann::json;

std::string SizeText(const cv::Size& s) { return fmt::format("{}x{}", s.width, s.height); }

// The board's inner corners in its own plane (z = 0), row by row like findChessboardCorners.
std::vector<cv::Point3f> BoardPoints(const ChessboardOptions& o) {
  std::vector<cv::Point3f> pts;
  for (int r = 0; r < o.rows; ++r)
    for (int c = 0; c < o.cols; ++c)
      pts.emplace_back(static_cast<float>(c * o.square_size), static_cast<float>(r * o.square_size), 0.f);
  return pts;
}

struct Photo {
  std::string path;
  cv::Mat grey;
};

// The most frequent size; ties go to the size seen first.
cv::Size MajoritySize(const std::vector<Photo>& photos) {
  std::map<std::pair<int, int>, int> count;
  cv::Size best;
  int best_n = 0;
  for (const auto& p : photos) {
    int n = ++count[{p.grey.cols, p.grey.rows}];
    if (n > best_n) {
      best_n = n;
      best = p.grey.size();
    }
  }
  return best;
}

StatusOr<CameraCalibration> Calibrate(const std::vector<std::string>& image_paths, const ChessboardOptions& o) {
  CameraCalibration out;
  std::vector<Photo> photos;
  for (const auto& path : image_paths) {
    auto img = ReadImage(path);
    if (!img.ok()) {
      out.skipped.push_back({path, img.status().ToString()});
      continue;
    }
    cv::Mat grey;
    cv::cvtColor(*img, grey, cv::COLOR_BGR2GRAY);
    photos.push_back({path, grey});
  }
  const cv::Size size = MajoritySize(photos);
  const cv::Size pattern(o.cols, o.rows);
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const auto& p : photos) {
    if (p.grey.size() != size) {
      out.skipped.push_back({p.path, "size " + SizeText(p.grey.size()) + " differs from the majority " + SizeText(size)});
      continue;
    }
    std::vector<cv::Point2f> corners;
    if (!cv::findChessboardCorners(p.grey, pattern, corners,
                                   cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
      out.skipped.push_back({p.path, fmt::format("chessboard corners ({}x{} inner) not found", o.cols, o.rows)});
      continue;
    }
    if (o.refine_corners) {
      cv::cornerSubPix(p.grey, corners, cv::Size(o.refine_window, o.refine_window), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 30, 1e-3));
    }
    image_points.push_back(std::move(corners));
    out.used.push_back(p.path);
  }
  if (image_points.size() < 3) {
    std::string why;
    for (const auto& s : out.skipped) why += "; " + s.path + ": " + s.reason;
    return InvalidArgumentError(fmt::format("chessboard found in {} of {} image(s), need at least 3{}",
                                            image_points.size(), image_paths.size(), why));
  }
  std::vector<std::vector<cv::Point3f>> object_points(image_points.size(), BoardPoints(o));
  cv::Mat K, dist, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat std_intrinsics, std_extrinsics;
  out.rms_px = cv::calibrateCamera(object_points, image_points, size, K, dist, rvecs, tvecs, std_intrinsics,
                                   std_extrinsics, per_view, 0);
  out.K = cv::Matx33d(K);
  out.distortion.assign(dist.begin<double>(), dist.end<double>());
  out.per_view_rms_px.assign(per_view.begin<double>(), per_view.end<double>());
  out.width = size.width;
  out.height = size.height;
  return out;
}

std::vector<std::vector<double>> Rows(const cv::Matx33d& K) {
  return {{K(0, 0), K(0, 1), K(0, 2)}, {K(1, 0), K(1, 1), K(1, 2)}, {K(2, 0), K(2, 1), K(2, 2)}};
}
}  // namespace

StatusOr<CameraCalibration> CalibrateChessboard(const std::vector<std::string>& image_paths,
                                                const ChessboardOptions& options) {
  if (options.cols < 2 || options.rows < 2) {
    return InvalidArgumentError(fmt::format("chessboard needs at least 2x2 inner corners, got {}x{}", options.cols,
                                            options.rows));
  }
  if (!(options.square_size > 0)) return InvalidArgumentError("chessboard square_size must be > 0");
  if (options.refine_window < 1) return InvalidArgumentError("chessboard refine_window must be >= 1");
  try {
    return Calibrate(image_paths, options);
  } catch (const cv::Exception& e) {
    return InternalError(std::string("OpenCV calibration failed: ") + e.what());
  }
}

Status WriteCalibrationJson(const std::string& path, const CameraCalibration& c) {
  json j;
  j["format"] = "scatdepth-camera-calibration";
  j["version"] = 1;
  j["width"] = c.width;
  j["height"] = c.height;
  j["K"] = Rows(c.K);
  j["distortion_model"] = "opencv k1 k2 p1 p2 k3";
  j["distortion"] = c.distortion;
  j["rms_px"] = c.rms_px;
  j["views"] = json::array();
  for (size_t i = 0; i < c.used.size(); ++i) {
    j["views"].push_back({{"path", c.used[i]}, {"rms_px", i < c.per_view_rms_px.size() ? c.per_view_rms_px[i] : 0.0}});
  }
  j["skipped"] = json::array();
  for (const auto& s : c.skipped) j["skipped"].push_back({{"path", s.path}, {"reason", s.reason}});
  return WriteFileAtomic(path, j.dump(2) + "\n");
}

StatusOr<CameraCalibration> ReadCalibrationJson(const std::string& path) {
  ASSIGN_OR_RETURN(std::string text, ReadFile(path));
  auto bad = [&](const std::string& m) { return InvalidArgumentError(path + ": " + m); };
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return bad("not a JSON object");
  CameraCalibration c;
  try {
    c.width = j.at("width").get<int>();
    c.height = j.at("height").get<int>();
    auto rows = j.at("K").get<std::vector<std::vector<double>>>();
    if (rows.size() != 3 || rows[0].size() != 3 || rows[1].size() != 3 || rows[2].size() != 3) {
      return bad("K must be 3 rows of 3 numbers");
    }
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) c.K(r, k) = rows[r][k];
    c.distortion = j.at("distortion").get<std::vector<double>>();
    c.rms_px = j.value("rms_px", 0.0);
    for (const auto& v : j.value("views", json::array())) {
      c.used.push_back(v.at("path").get<std::string>());
      c.per_view_rms_px.push_back(v.at("rms_px").get<double>());
    }
    for (const auto& s : j.value("skipped", json::array())) {
      c.skipped.push_back({s.at("path").get<std::string>(), s.at("reason").get<std::string>()});
    }
  } catch (const json::exception& e) {
    return bad(e.what());
  }
  if (c.width <= 0 || c.height <= 0) return bad("width and height must be positive");
  const cv::Matx33d& K = c.K;
  bool finite = true;
  for (int i = 0; i < 9; ++i) finite = finite && std::isfinite(K.val[i]);
  if (!finite || !(K(0, 0) > 0) || !(K(1, 1) > 0) || K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1) {
    return bad("K must be a pinhole matrix [[fx s cx] [0 fy cy] [0 0 1]] with fx, fy > 0");
  }
  if (c.distortion.size() != 5) return bad("distortion must be 5 numbers (k1 k2 p1 p2 k3)");
  for (double d : c.distortion)
    if (!std::isfinite(d)) return bad("distortion must be finite");
  return c;
}

Status WriteVideoIntrinsics(const std::string& path, double fx, double fy, double cx, double cy, int width,
                            int height) {
  if (!(fx > 0) || !(fy > 0) || width <= 0 || height <= 0 || !std::isfinite(cx) || !std::isfinite(cy)) {
    return InvalidArgumentError(fmt::format("video intrinsics need fx, fy, width, height > 0; got {} {} {} {} {} {}",
                                            fx, fy, cx, cy, width, height));
  }
  return WriteFileAtomic(path, fmt::format("# fx fy cx cy width height (pixels of the frames as stored)\n"
                                           "{:.6f} {:.6f} {:.6f} {:.6f} {} {}\n",
                                           fx, fy, cx, cy, width, height));
}

}  // namespace scat
