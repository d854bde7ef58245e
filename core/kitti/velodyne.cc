// Velodyne scans and their projection; see velodyne.h.
#include "core/kitti/velodyne.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "core/io/file.h"
#include "core/kitti/layout.h"

namespace scat::kitti {

StatusOr<std::vector<VelodynePoint>> ParseVelodyneScan(std::string_view bytes) {
  static_assert(sizeof(VelodynePoint) == 16, "VelodynePoint must be four packed float32");
  if (bytes.size() % sizeof(VelodynePoint) != 0)
    return DataLossError("Velodyne scan of " + std::to_string(bytes.size()) +
                         " bytes is not a whole number of 16-byte points (truncated?)");
  std::vector<VelodynePoint> points(bytes.size() / sizeof(VelodynePoint));
  if (!points.empty()) std::memcpy(points.data(), bytes.data(), bytes.size());
  return points;
}

StatusOr<std::vector<VelodynePoint>> ReadVelodyneScan(const std::string& path) {
  auto bytes = ReadFile(path);
  if (!bytes.ok()) {
    if (bytes.status().code() == StatusCode::kNotFound) return NotFoundError("Velodyne scan not found: " + path);
    return bytes.status();
  }
  auto points = ParseVelodyneScan(*bytes);
  if (!points.ok()) return points.status().WithContext(path);
  return points;
}

StatusOr<cv::Mat> ProjectVelodyne(const std::vector<VelodynePoint>& points, const Mat34& P, int width,
                                  int height) {
  if (width <= 0 || height <= 0)
    return InvalidArgumentError("projection size must be positive, got " + std::to_string(width) + "x" +
                                std::to_string(height));
  constexpr double kNone = std::numeric_limits<double>::infinity();
  cv::Mat nearest(height, width, CV_64F, cv::Scalar(kNone));
  for (const VelodynePoint& p : points) {
    if (!(p.x >= 0)) continue;  // behind the LiDAR (and NaN)
    const double X = p.x, Y = p.y, Z = p.z;
    const double x = P[0] * X + P[1] * Y + P[2] * Z + P[3];
    const double y = P[4] * X + P[5] * Y + P[6] * Z + P[7];
    const double z = P[8] * X + P[9] * Y + P[10] * Z + P[11];
    if (z == 0) continue;
    // std::nearbyint rounds half to even in the default rounding mode, as np.round does.
    const double u = std::nearbyint(x / z) - 1, v = std::nearbyint(y / z) - 1;
    if (!std::isfinite(u) || !std::isfinite(v)) continue;
    if (u < 0 || v < 0 || u >= width || v >= height) continue;
    double& d = nearest.at<double>(int(v), int(u));
    d = std::min(d, z);
  }
  cv::Mat depth(height, width, CV_32F);
  for (int r = 0; r < height; ++r) {
    const double* s = nearest.ptr<double>(r);
    float* o = depth.ptr<float>(r);
    for (int c = 0; c < width; ++c) o[c] = (s[c] == kNone || s[c] < 0) ? 0.f : static_cast<float>(s[c]);
  }
  return depth;
}

StatusOr<cv::Mat> VelodyneDepthGt(const std::string& root, const std::string& folder, int frame, char side) {
  const std::string date = DateOfFolder(folder);
  ASSIGN_OR_RETURN(CamToCamCalibration cam, ReadCamToCam(CamToCamPath(root, date)));
  ASSIGN_OR_RETURN(VeloToCamCalibration velo, ReadVeloToCam(VeloToCamPath(root, date)));
  const int camera = CameraOfSide(side);
  ASSIGN_OR_RETURN(Mat34 P, VeloToImage(cam, velo, camera));
  const RectifiedCamera& c = cam.cameras.at(camera);
  ASSIGN_OR_RETURN(std::vector<VelodynePoint> points, ReadVelodyneScan(VelodynePath(root, folder, frame)));
  return ProjectVelodyne(points, P, c.width, c.height);
}

}  // namespace scat::kitti
