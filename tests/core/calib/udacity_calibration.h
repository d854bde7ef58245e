// The Udacity dash camera's calibration from ../shared/data/udacity_dashcam/camera_cal, computed
// once per test binary (twenty 1280x720 photos take a few seconds).
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "core/calib/chessboard.h"
#include "tests/test_util.h"

namespace scat::testing {

inline const char* kUdacityCalibrationDir = "data/udacity_dashcam/camera_cal";

// REQUIRES: HaveShared(kUdacityCalibrationDir).
inline const StatusOr<CameraCalibration>& UdacityCalibration() {
  static const StatusOr<CameraCalibration> calib = [] {
    std::vector<std::string> paths;
    for (const auto& e : std::filesystem::directory_iterator(SharedDir() + "/" + kUdacityCalibrationDir))
      if (e.path().extension() == ".jpg") paths.push_back(e.path().string());
    std::sort(paths.begin(), paths.end());
    return CalibrateChessboard(paths, ChessboardOptions{});
  }();
  return calib;
}

}  // namespace scat::testing
