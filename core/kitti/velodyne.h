// KITTI Velodyne scans (`velodyne_points/data/%010d.bin`) and the sparse depth ground truth
// they give when projected into a rectified camera, exactly as Monodepth2's
// `generate_depth_map` does it (REFERENCE §3):
//
//   P = P_rect_0c · R_rect_00 · [R | T]            (kitti::VeloToImage)
//   keep points with x_velo >= 0
//   (x, y, z) = P · [x_velo y_velo z_velo 1]ᵀ;  u = round(x / z) − 1,  v = round(y / z) − 1
//   keep 0 <= u < width, 0 <= v < height           (S_rect_0c)
//   depth(v, u) = min over the points that hit the pixel of z; negative minima become 0
//
// `round` is NumPy's (half to even). z is the third row of P applied to the point, the
// camera's forward distance (plus P_rect's tiny third-row offset, as in the reference). The
// reference divides by z without a check, so a point just in front of the LiDAR but behind
// the camera (0 <= x_velo, z < 0) can land in the image; it then zeroes its pixel, and that
// is kept here. Points with z == 0 or a non-finite projection are dropped.
//
// Depth maps are CV_32FC1 metres, 0 = no point. Pure functions plus file reads; thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <string_view>
#include <vector>

#include "core/kitti/calib.h"
#include "core/util/status.h"

namespace scat::kitti {

// One LiDAR return, as stored: float32 x, y, z (metres, Velodyne frame: x forward, y left,
// z up) and reflectance.
struct VelodynePoint {
  float x = 0, y = 0, z = 0, reflectance = 0;
};

// DATA_LOSS when the size is not a multiple of 16 bytes.
StatusOr<std::vector<VelodynePoint>> ParseVelodyneScan(std::string_view bytes);
// NOT_FOUND naming the path when missing; DATA_LOSS (naming it) as ParseVelodyneScan.
StatusOr<std::vector<VelodynePoint>> ReadVelodyneScan(const std::string& path);

// Projects a scan through `velo_to_image` (3x4, from VeloToImage) into a width x height depth
// map. INVALID_ARGUMENT for a non-positive size.
StatusOr<cv::Mat> ProjectVelodyne(const std::vector<VelodynePoint>& points, const Mat34& velo_to_image,
                                  int width, int height);

// The LiDAR depth of (folder, frame, side) of a KITTI raw root: reads the date folder's two
// calibration files and the scan, projects into camera 2 ('l') or 3 ('r') at its S_rect size.
// Errors as ReadCamToCam, ReadVeloToCam, VeloToImage and ReadVelodyneScan.
StatusOr<cv::Mat> VelodyneDepthGt(const std::string& root, const std::string& folder, int frame, char side = 'l');

}  // namespace scat::kitti
