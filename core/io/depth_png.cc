#include "core/io/depth_png.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>

#include "core/io/file.h"
#include "core/io/image.h"

namespace scat {

StatusOr<cv::Mat> DepthToUint16(const cv::Mat& depth_m) {
  if (depth_m.empty() || depth_m.type() != CV_32FC1)
    return InvalidArgumentError("depth map must be a non-empty float32 single-channel image");
  cv::Mat out(depth_m.size(), CV_16UC1);
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* s = depth_m.ptr<float>(y);
    uint16_t* d = out.ptr<uint16_t>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      float v = s[x];
      if (!std::isfinite(v) || v <= 0.f) { d[x] = 0; continue; }
      double q = std::round(static_cast<double>(v) * kDepthPngScale);
      d[x] = static_cast<uint16_t>(std::min(65535.0, std::max(1.0, q)));
    }
  }
  return out;
}

StatusOr<cv::Mat> Uint16ToDepth(const cv::Mat& png16) {
  if (png16.empty() || png16.type() != CV_16UC1)
    return InvalidArgumentError("depth PNG must be single-channel 16-bit");
  cv::Mat out;
  png16.convertTo(out, CV_32FC1, 1.0 / kDepthPngScale);
  return out;
}

Status WriteDepthPng(const std::string& path, const cv::Mat& depth_m) {
  ASSIGN_OR_RETURN(cv::Mat u16, DepthToUint16(depth_m));
  return WritePng(path, u16);
}

StatusOr<cv::Mat> ReadDepthPng(const std::string& path) {
  ASSIGN_OR_RETURN(std::string bytes, ReadFile(path));
  cv::Mat img;
  try {
    cv::Mat buf(1, static_cast<int>(bytes.size()), CV_8U, bytes.data());
    img = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return InvalidArgumentError(path + ": cannot decode depth PNG: " + e.what());
  }
  if (img.empty()) return InvalidArgumentError(path + ": cannot decode depth PNG");
  auto d = Uint16ToDepth(img);
  if (!d.ok()) return d.status().WithContext(path);
  return d;
}

}  // namespace scat
