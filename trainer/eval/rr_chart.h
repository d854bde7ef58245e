// A bar chart of the per-corruption Resilience Rate (RR, %) of a robustness evaluation,
// drawn with OpenCV: one bar per corruption in the summary's order, coloured by RoboDepth
// group, a dashed line at the mRR, the value above each bar and the name below it.
//
// Pure functions (WriteRrChart also writes a file, atomically); thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "core/metrics/robustness.h"
#include "core/util/status.h"

namespace scat::eval {

struct RrChartOptions {
  // Image size in pixels. Default: 1200 x 520.
  int width = 1200;
  int height = 520;
  // Title drawn at the top. Default: "Resilience rate per corruption".
  std::string title = "Resilience rate per corruption";
};

// 8-bit BGR image. INVALID_ARGUMENT for a summary without corruptions or a size below
// 200 x 200.
StatusOr<cv::Mat> DrawRrChart(const metrics::RobustnessSummary& summary, const RrChartOptions& options = {});
// DrawRrChart, encoded as PNG and written atomically.
Status WriteRrChart(const std::string& path, const metrics::RobustnessSummary& summary,
                    const RrChartOptions& options = {});

}  // namespace scat::eval
