// FloatImage: a plain row-major H x W x C buffer of float or double, the working type of the
// corruption code (NumPy's arrays in the original), plus the conversions to and from 8-bit
// OpenCV images that the original performs (`x / 255.` in, clip + `np.uint8` truncation out).
//
// Thread-safety: values; no shared state.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace scat::corrupt {

template <typename T>
struct FloatImage {
  int h = 0, w = 0, c = 0;
  std::vector<T> v;

  FloatImage() = default;
  FloatImage(int h_, int w_, int c_, T fill = T(0)) : h(h_), w(w_), c(c_), v(size_t(h_) * w_ * c_, fill) {}
  T& at(int y, int x, int ch) { return v[(size_t(y) * w + x) * c + ch]; }
  const T& at(int y, int x, int ch) const { return v[(size_t(y) * w + x) * c + ch]; }
  size_t size() const { return v.size(); }
};
using ImageD = FloatImage<double>;
using ImageF = FloatImage<float>;

// `np.array(x) / 255.` (float64) of an 8-bit image. REQUIRES: CV_8U, any channel count.
inline ImageD ToUnitDouble(const cv::Mat& m) {
  ImageD out(m.rows, m.cols, m.channels());
  for (int y = 0; y < m.rows; ++y) {
    const uint8_t* p = m.ptr<uint8_t>(y);
    double* o = &out.v[size_t(y) * m.cols * out.c];
    for (int i = 0; i < m.cols * out.c; ++i) o[i] = p[i] / 255.;
  }
  return out;
}

// `np.array(x).astype(float64)` without scaling.
inline ImageD ToDouble(const cv::Mat& m) {
  ImageD out(m.rows, m.cols, m.channels());
  for (int y = 0; y < m.rows; ++y) {
    const uint8_t* p = m.ptr<uint8_t>(y);
    double* o = &out.v[size_t(y) * m.cols * out.c];
    for (int i = 0; i < m.cols * out.c; ++i) o[i] = p[i];
  }
  return out;
}

// `np.uint8(np.clip(x, lo, hi) * scale)`: clipping, then truncation toward zero.
template <typename T>
inline cv::Mat ClipTruncate(const FloatImage<T>& x, T lo, T hi, T scale) {
  cv::Mat out(x.h, x.w, CV_MAKETYPE(CV_8U, x.c));
  for (int y = 0; y < x.h; ++y) {
    uint8_t* o = out.ptr<uint8_t>(y);
    const T* p = &x.v[size_t(y) * x.w * x.c];
    for (int i = 0; i < x.w * x.c; ++i) {
      const T v = std::min(std::max(p[i], lo), hi) * scale;
      o[i] = static_cast<uint8_t>(std::min(std::max(v, T(0)), T(255)));
    }
  }
  return out;
}

}  // namespace scat::corrupt
