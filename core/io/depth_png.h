// Depth maps as 16-bit PNG in the KITTI convention: value = round(metres x 256), 0 = no depth.
//
// Depths beyond 65535/256 = 255.996 m are clamped; non-finite and non-positive depths become 0.
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "core/util/status.h"

namespace scat {

inline constexpr double kDepthPngScale = 256.0;

// float32 metres (CV_32FC1) -> CV_16UC1.
StatusOr<cv::Mat> DepthToUint16(const cv::Mat& depth_m);
// CV_16UC1 -> float32 metres, 0 where invalid.
StatusOr<cv::Mat> Uint16ToDepth(const cv::Mat& png16);

Status WriteDepthPng(const std::string& path, const cv::Mat& depth_m);
// INVALID_ARGUMENT unless the file is a single-channel 16-bit PNG.
StatusOr<cv::Mat> ReadDepthPng(const std::string& path);

}  // namespace scat
