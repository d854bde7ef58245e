#include "core/io/colormap.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace scat {

StatusOr<cv::Mat> ColorizeDisparity(const cv::Mat& disparity) {
  if (disparity.empty() || disparity.type() != CV_32FC1)
    return InvalidArgumentError("disparity must be a non-empty float32 single-channel image");
  std::vector<float> v;
  v.reserve(disparity.total());
  for (int y = 0; y < disparity.rows; ++y) {
    const float* p = disparity.ptr<float>(y);
    for (int x = 0; x < disparity.cols; ++x)
      if (std::isfinite(p[x])) v.push_back(p[x]);
  }
  if (v.empty()) return InvalidArgumentError("disparity has no finite values");
  size_t k = static_cast<size_t>(0.95 * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  float vmax = v[k];
  float vmin = *std::min_element(v.begin(), v.end());
  float range = std::max(vmax - vmin, 1e-12f);
  cv::Mat u8;
  cv::Mat clean;
  cv::patchNaNs(clean = disparity.clone(), vmin);
  clean.convertTo(u8, CV_8UC1, 255.0 / range, -255.0 * vmin / range);  // saturating cast clips
  cv::Mat bgr;
  cv::applyColorMap(u8, bgr, cv::COLORMAP_MAGMA);
  return bgr;
}

}  // namespace scat
