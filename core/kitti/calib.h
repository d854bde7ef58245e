// KITTI raw calibration files: calib_cam_to_cam.txt and calib_velo_to_cam.txt.
//
// Both are lines of `key: value…`; numeric values are whitespace-separated floats, other
// values (calib_time) are kept as text. Parsing is tolerant of unknown keys and of
// non-numeric values, as the KITTI devkit and Monodepth2's read_calib_file are, and strict
// about the sizes of the keys it interprets (P_rect_0i: 12, R_rect_0i: 9, S_rect_0i: 2,
// R: 9, T: 3): a wrong count is INVALID_ARGUMENT naming the key.
//
// Matrices are row-major std::arrays of double. Values, no ownership; thread-safe.
#pragma once

#include <array>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry/intrinsics.h"
#include "core/util/status.h"

namespace scat::kitti {

using Mat3 = std::array<double, 9>;    // row-major 3x3
using Mat34 = std::array<double, 12>;  // row-major 3x4
using Vec3d = std::array<double, 3>;

inline constexpr Mat3 kIdentity3 = {1, 0, 0, 0, 1, 0, 0, 0, 1};

// Raw `key -> value text` of a calibration file.
using CalibEntries = std::map<std::string, std::string>;

// INVALID_ARGUMENT for a non-empty line without ':' or an empty key.
StatusOr<CalibEntries> ParseCalibEntries(std::string_view text);
// The floats of `key`; NOT_FOUND when absent, INVALID_ARGUMENT when not `count` numbers.
StatusOr<std::vector<double>> CalibFloats(const CalibEntries& entries, const std::string& key, size_t count);

// One rectified camera of calib_cam_to_cam.txt.
struct RectifiedCamera {
  // P_rect_0i: projection of rectified camera-0 coordinates into image i. Default: zeros.
  Mat34 P_rect{};
  // R_rect_0i: rectifying rotation. Default: identity.
  Mat3 R_rect = kIdentity3;
  // S_rect_0i: rectified image width and height in pixels. Default: 0 x 0.
  int width = 0;
  int height = 0;
};

struct CamToCamCalibration {
  // calib_time text, copied through. Default: empty (written as a fixed placeholder).
  std::string calib_time;
  // Cameras by index 0..3 (image_0i). Only those present in the file; cameras with an
  // incomplete set of P_rect/S_rect keys are left out. Default: none.
  std::map<int, RectifiedCamera> cameras;
};

struct VeloToCamCalibration {
  // Rotation from Velodyne to camera-0 coordinates. Default: identity.
  Mat3 R = kIdentity3;
  // Translation in metres. Default: zeros.
  Vec3d T{};
  // calib_time text. Default: empty.
  std::string calib_time;
};

StatusOr<CamToCamCalibration> ParseCamToCam(std::string_view text);
StatusOr<CamToCamCalibration> ReadCamToCam(const std::string& path);
// Writes calib_time, corner_dist and, per camera, S/K/D/R/T (unrectified, derived from the
// rectified values: K = P_rect[:, :3], D = 0, R = I, T = P_rect[:, 3] / fx) and
// S_rect/R_rect/P_rect, in KITTI's order and %e format.
std::string FormatCamToCam(const CamToCamCalibration& calib);
Status WriteCamToCam(const std::string& path, const CamToCamCalibration& calib);

StatusOr<VeloToCamCalibration> ParseVeloToCam(std::string_view text);
StatusOr<VeloToCamCalibration> ReadVeloToCam(const std::string& path);
std::string FormatVeloToCam(const VeloToCamCalibration& calib);
Status WriteVeloToCam(const std::string& path, const VeloToCamCalibration& calib);

// Normalised intrinsics of a camera (fx / width, fy / height, cx / width, cy / height):
// what the trainer scales to its own resolution. INVALID_ARGUMENT when the size is unknown.
StatusOr<NormalizedIntrinsics> NormalizedIntrinsicsOf(const RectifiedCamera& cam);

// A pinhole camera with the given intrinsics in pixels (P_rect = [K | 0], R_rect = I).
RectifiedCamera PinholeCamera(double fx, double fy, double cx, double cy, int width, int height,
                              double baseline_m = 0.0);

// P_rect_0c · R_rect_00 · [R | T]: Velodyne points to homogeneous image-c pixels (REFERENCE §3).
// NOT_FOUND when camera 0 or camera c is missing.
StatusOr<Mat34> VeloToImage(const CamToCamCalibration& cam, const VeloToCamCalibration& velo, int camera);

}  // namespace scat::kitti
