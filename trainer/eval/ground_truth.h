// Where the evaluator's depth ground truth comes from.
//
//   kVelodyne   the frame's LiDAR scan projected into the camera (kitti::VelodyneDepthGt):
//               Eigen's original protocol on KITTI raw.
//   kAnnotated  the uint16 PNG at kitti::DepthGtPath (KITTI's data_depth_annotated
//               convention, and what TinyCity writes).
//
// Both give CV_32FC1 metres, 0 = no depth. Pure functions plus file reads; thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <string_view>

#include "core/kitti/split.h"
#include "core/util/status.h"

namespace scat::eval {

enum class GtSource { kVelodyne, kAnnotated };

// "velodyne", "annotated".
const char* GtSourceName(GtSource source);
// INVALID_ARGUMENT naming the two accepted spellings.
StatusOr<GtSource> ParseGtSource(std::string_view name);

// The ground truth of one split entry under `data_root`. NOT_FOUND naming the missing file
// (scan, calibration or PNG); other errors as the readers, with the entry as context.
StatusOr<cv::Mat> LoadGroundTruth(const std::string& data_root, const kitti::SplitEntry& entry, GtSource source);

// "<folder> <frame> <side>", the entry's split-file line (for messages and reports).
std::string EntryName(const kitti::SplitEntry& entry);

}  // namespace scat::eval
