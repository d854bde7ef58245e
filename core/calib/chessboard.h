// Camera calibration from photos of a chessboard (OpenCV's calib3d), and the files it lives in.
//
// CalibrateChessboard finds the board's inner corners in each photo, refines them to
// sub-pixel accuracy and fits a pinhole K with OpenCV's five-coefficient distortion model
// (k1 k2 p1 p2 k3). Photos are taken as evidence, not trusted: one whose size differs from the
// majority's, that cannot be decoded, or where the board is not found is skipped with the
// reason, so a user sees why a view did not count.
//
// A calibration is stored as JSON (WriteCalibrationJson / ReadCalibrationJson); the trainer's
// video source reads plain pixel intrinsics (WriteVideoIntrinsics, the format of
// train::ReadVideoIntrinsics).
//
// Thread-safety: free functions; they read and write only the files named.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/util/status.h"

namespace scat {

struct ChessboardOptions {
  // Inner corners per row (where four squares meet). Default: 9.
  int cols = 9;
  // Inner corners per column. Default: 6.
  int rows = 6;
  // Side of one square in the unit the extrinsics come out in; K does not depend on it.
  // Default: 1.0.
  double square_size = 1.0;
  // Refine the detected corners with cv::cornerSubPix. Default: true.
  bool refine_corners = true;
  // Half side of cornerSubPix's search window in pixels. Default: 11 (for 640-1920 px wide
  // photos; smaller boards in the image need less).
  int refine_window = 11;
};

// A photo that did not take part, and why ("size 1281x721 differs from the majority 1280x720",
// "chessboard corners not found", a decode error).
struct SkippedView {
  std::string path;
  std::string reason;
};

struct CameraCalibration {
  // Pinhole camera matrix in pixels of a width x height image.
  cv::Matx33d K = cv::Matx33d::eye();
  // OpenCV's k1 k2 p1 p2 k3.
  std::vector<double> distortion = std::vector<double>(5, 0.0);
  int width = 0;
  int height = 0;
  // Reprojection error over all used views (root mean square, pixels).
  double rms_px = 0;
  // Parallel to `used`: each view's own RMS reprojection error.
  std::vector<double> per_view_rms_px;
  // The photos that took part, in input order.
  std::vector<std::string> used;
  std::vector<SkippedView> skipped;
};

// Calibrates from the photos. INVALID_ARGUMENT for bad options (fewer than 2 corners a side,
// square_size <= 0) or when fewer than 3 views have the board (the message lists the skipped
// views); INTERNAL when OpenCV throws.
StatusOr<CameraCalibration> CalibrateChessboard(const std::vector<std::string>& image_paths,
                                                const ChessboardOptions& options = {});

// JSON with K, distortion, size, RMS, the per-view errors and the skipped views; written
// atomically (WriteFileAtomic).
Status WriteCalibrationJson(const std::string& path, const CameraCalibration& calib);

// NOT_FOUND when missing, INVALID_ARGUMENT for malformed JSON or values (K not a positive
// pinhole matrix, distortion not 5 numbers, size not positive).
StatusOr<CameraCalibration> ReadCalibrationJson(const std::string& path);

// The trainer's video intrinsics file: one line `fx fy cx cy width height`, pixels of the
// frames as stored (after a '#' comment line). Written atomically. INVALID_ARGUMENT for
// non-positive focal lengths or size.
Status WriteVideoIntrinsics(const std::string& path, double fx, double fy, double cx, double cy, int width,
                            int height);

}  // namespace scat
