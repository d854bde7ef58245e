// Summary statistics of one depth map (what a served response reports beside the map):
// minimum, maximum, mean and median in metres.
//
// The median is exact (the element of rank n/2, 0-based, as std::nth_element over a copy
// would give) without copying the map: a 4096-bin histogram between the minimum and the
// maximum finds the bin holding that rank, and only that bin's values are selected among.
//
// Thread-safety: pure function.
#pragma once

#include <opencv2/core.hpp>

#include "core/util/status.h"

namespace scat {

struct DepthStats {
  float min = 0, max = 0, mean = 0, median = 0;
};

// depth: non-empty CV_32FC1 of finite values (any layout). INVALID_ARGUMENT otherwise.
StatusOr<DepthStats> ComputeDepthStats(const cv::Mat& depth);

}  // namespace scat
