// Colour-mapped disparity for people to look at (the Monodepth2 convention: magma, with the
// 95th percentile of the disparity as the top of the scale).
#pragma once

#include <opencv2/core.hpp>

#include "core/util/status.h"

namespace scat {

// disparity: CV_32FC1 (any positive scale). Returns CV_8UC3 BGR.
StatusOr<cv::Mat> ColorizeDisparity(const cv::Mat& disparity);

}  // namespace scat
