#include "core/estimator/depth_stats.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace scat {
namespace {

constexpr int kBins = 4096;

// Calls f(value) for every element, row by row (the map need not be continuous).
template <typename F>
void ForEach(const cv::Mat& m, F&& f) {
  for (int r = 0; r < m.rows; ++r) {
    const float* p = m.ptr<float>(r);
    for (int c = 0; c < m.cols; ++c) f(p[c]);
  }
}

}  // namespace

StatusOr<DepthStats> ComputeDepthStats(const cv::Mat& depth) {
  if (depth.empty() || depth.type() != CV_32FC1) return InvalidArgumentError("depth statistics need a non-empty CV_32FC1 map");
  if (!cv::checkRange(depth)) return InvalidArgumentError("depth map holds a non-finite value");
  DepthStats s;
  double lo = 0, hi = 0;
  cv::minMaxLoc(depth, &lo, &hi);
  s.min = static_cast<float>(lo);
  s.max = static_cast<float>(hi);
  s.mean = static_cast<float>(cv::mean(depth)[0]);
  const size_t n = depth.total(), k = n / 2;
  if (lo == hi) {
    s.median = s.min;
    return s;
  }
  const double scale = kBins / (hi - lo);
  auto bin_of = [&](float v) { return std::min(kBins - 1, static_cast<int>((v - lo) * scale)); };
  std::vector<size_t> counts(kBins, 0);
  ForEach(depth, [&](float v) { ++counts[static_cast<size_t>(bin_of(v))]; });
  size_t below = 0;
  int bin = 0;
  while (below + counts[static_cast<size_t>(bin)] <= k) below += counts[static_cast<size_t>(bin++)];
  std::vector<float> in_bin;
  in_bin.reserve(counts[static_cast<size_t>(bin)]);
  ForEach(depth, [&](float v) {
    if (bin_of(v) == bin) in_bin.push_back(v);
  });
  std::nth_element(in_bin.begin(), in_bin.begin() + static_cast<std::ptrdiff_t>(k - below), in_bin.end());
  s.median = in_bin[k - below];
  return s;
}

}  // namespace scat
