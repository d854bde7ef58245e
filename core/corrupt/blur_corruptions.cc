// defocus_blur, glass_blur and zoom_blur of imagecorruptions v1.1.2, and its clipped_zoom.
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>

#include "core/corrupt/corruption_impl.h"
#include "core/corrupt/ndimage.h"

namespace scat::corrupt::internal {

std::vector<double> NumpyArange(double start, double stop, double step) {
  const auto n = static_cast<int64_t>(std::ceil((stop - start) / step));
  std::vector<double> v;
  if (n <= 0) return v;
  v.push_back(start);
  if (n > 1) v.push_back(start + step);
  const double delta = (n > 1 ? v[1] : start + step) - start;
  for (int64_t i = 2; i < n; ++i) v.push_back(start + double(i) * delta);
  return v;
}

template <typename T>
FloatImage<T> ClippedZoom(const FloatImage<T>& x, double z, bool crop_to_input) {
  const int ch = static_cast<int>(std::ceil(x.h / z));
  const int cw = static_cast<int>(std::ceil(x.w / z));
  const int top = (x.h - ch) / 2, left = (x.w - cw) / 2;
  FloatImage<T> crop(ch, cw, x.c);
  for (int y = 0; y < ch; ++y)
    for (int xx = 0; xx < cw; ++xx)
      for (int c = 0; c < x.c; ++c) crop.at(y, xx, c) = x.at(top + y, left + xx, c);
  return crop_to_input ? ZoomLinear(crop, z, x.h, x.w) : ZoomLinear(crop, z);
}
template ImageD ClippedZoom(const ImageD&, double, bool);
template ImageF ClippedZoom(const ImageF&, double, bool);

cv::Mat DefocusBlur(const cv::Mat& img, int s, Context&) {
  static const double kC[5][2] = {{3, 0.1}, {4, 0.5}, {6, 0.5}, {8, 0.5}, {10, 0.5}};
  const int radius = static_cast<int>(kC[s][0]);
  const int half = radius <= 8 ? 8 : radius;
  const cv::Size ksize = radius <= 8 ? cv::Size(3, 3) : cv::Size(5, 5);
  cv::Mat disk(2 * half + 1, 2 * half + 1, CV_32F);
  float sum = 0;
  for (int y = -half; y <= half; ++y)
    for (int x = -half; x <= half; ++x) {
      const float v = (x * x + y * y) <= radius * radius ? 1.f : 0.f;
      disk.at<float>(y + half, x + half) = v;
      sum += v;
    }
  disk /= sum;
  cv::Mat kernel;
  cv::GaussianBlur(disk, kernel, ksize, kC[s][1]);
  ImageD xd = ToUnitDouble(img);  // x / 255. exactly (a cv::Mat division would multiply by 1/255)
  cv::Mat x(img.rows, img.cols, CV_64FC3, xd.v.data());
  std::vector<cv::Mat> chans;
  cv::split(x, chans);
  for (auto& c : chans) cv::filter2D(c, c, -1, kernel);
  cv::Mat merged;
  cv::merge(chans, merged);
  ImageD out(img.rows, img.cols, 3);
  std::memcpy(out.v.data(), merged.ptr<double>(0), out.size() * sizeof(double));
  return ClipTruncate(out, 0., 1., 255.);
}

cv::Mat GlassBlur(const cv::Mat& img, int s, Context& ctx) {
  static const double kSigma[5] = {0.7, 0.9, 1, 1.1, 1.5};
  static const int kDelta[5] = {1, 2, 2, 3, 4}, kIter[5] = {2, 1, 3, 2, 2};
  const double sigma = kSigma[s];
  const int d = kDelta[s];
  ImageD g = GaussianFilter(ToUnitDouble(img), sigma, sigma, BorderMode::kNearest, 4.0);
  cv::Mat x = ClipTruncate(g, -1e300, 1e300, 255.);  // np.uint8(... * 255), no clip
  const int H = x.rows, W = x.cols;
  for (int it = 0; it < kIter[s]; ++it)
    for (int h = H - d; h > d; --h)
      for (int w = W - d; w > d; --w) {
        const int dx = static_cast<int>(ctx.rng.RandInt(-d, d));
        const int dy = static_cast<int>(ctx.rng.RandInt(-d, d));
        const int hp = h + dy, wp = w + dx;
        // The original's tuple "swap" of NumPy views copies one way only.
        if (hp < 0 || hp >= H || wp < 0 || wp >= W) continue;
        const uint8_t* src = x.ptr<uint8_t>(hp) + 3 * wp;
        uint8_t* dst = x.ptr<uint8_t>(h) + 3 * w;
        dst[0] = src[0]; dst[1] = src[1]; dst[2] = src[2];
      }
  g = GaussianFilter(ToUnitDouble(x), sigma, sigma, BorderMode::kNearest, 4.0);
  return ClipTruncate(g, 0., 1., 255.);
}

cv::Mat ZoomBlur(const cv::Mat& img, int s, Context&) {
  static const double kArange[5][3] = {{1, 1.11, 0.01}, {1, 1.16, 0.01}, {1, 1.21, 0.02},
                                       {1, 1.26, 0.02}, {1, 1.31, 0.03}};
  const auto zooms = NumpyArange(kArange[s][0], kArange[s][1], kArange[s][2]);
  ImageF x(img.rows, img.cols, 3);
  const uint8_t* p = img.ptr<uint8_t>(0);
  for (size_t i = 0; i < x.size(); ++i) x.v[i] = static_cast<float>(p[i] / 255.);
  ImageF out(x.h, x.w, 3, 0.f);
  for (double z : zooms) {
    const ImageF layer = ClippedZoom(x, z, /*crop_to_input=*/true);
    for (size_t i = 0; i < out.size(); ++i) out.v[i] += layer.v[i];
  }
  const float n = static_cast<float>(zooms.size() + 1);
  for (size_t i = 0; i < x.size(); ++i) x.v[i] = (x.v[i] + out.v[i]) / n;
  return ClipTruncate(x, 0.f, 1.f, 255.f);
}

}  // namespace scat::corrupt::internal
