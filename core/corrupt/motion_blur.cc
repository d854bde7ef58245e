// motion_blur of imagecorruptions v1.1.2 (the NumPy shift-and-add version, not Wand) and the
// `_motion_blur` helper that snow shares.
#include <cmath>

#include "core/corrupt/corruption_impl.h"
#include "core/corrupt/ndimage.h"

namespace scat::corrupt::internal {

ImageD MotionBlurShifts(const ImageD& x, int radius, double sigma, double angle_deg) {
  const int width = radius * 2 + 1;
  std::vector<double> k(width);
  for (int i = 0; i < width; ++i)
    k[i] = std::exp(-double(i * i) / (2 * (sigma * sigma))) / (std::sqrt(2 * M_PI) * sigma);
  const double z = NumpyPairwiseSum(k.data(), k.size());
  for (double& v : k) v = v / z;
  const double rad = angle_deg * (M_PI / 180.0);
  const double p0 = width * std::sin(rad), p1 = width * std::cos(rad);
  const double hyp = std::hypot(p0, p1);
  ImageD out(x.h, x.w, x.c, 0.0);
  for (int i = 0; i < width; ++i) {
    const int dy = -static_cast<int>(std::ceil((i * p0) / hyp - 0.5));
    const int dx = -static_cast<int>(std::ceil((i * p1) / hyp - 0.5));
    if (std::abs(dy) >= x.h || std::abs(dx) >= x.w) break;
    // `shift`: roll, then repeat the edge row/column into the wrapped part; i.e. the source of
    // (y, x) is (clamp(y - dy), clamp(x - dx)).
    const double w = k[i];
    const int C = x.c;
    const int x0 = std::max(0, dx), x1 = std::min(x.w, x.w + dx);
    for (int y = 0; y < x.h; ++y) {
      const int sy = std::min(std::max(y - dy, 0), x.h - 1);
      const double* src = &x.v[size_t(sy) * x.w * C];
      double* dst = &out.v[size_t(y) * x.w * C];
      for (int xx = 0; xx < x0; ++xx)
        for (int ch = 0; ch < C; ++ch) dst[xx * C + ch] = dst[xx * C + ch] + w * src[ch];
      const double* s2 = src - ptrdiff_t(dx) * C;
      for (ptrdiff_t j = ptrdiff_t(x0) * C; j < ptrdiff_t(x1) * C; ++j) dst[j] = dst[j] + w * s2[j];
      const double* last = src + size_t(x.w - 1) * C;
      for (int xx = x1; xx < x.w; ++xx)
        for (int ch = 0; ch < C; ++ch) dst[xx * C + ch] = dst[xx * C + ch] + w * last[ch];
    }
  }
  return out;
}

cv::Mat MotionBlur(const cv::Mat& img, int s, Context& ctx) {
  static const int kC[5][2] = {{10, 3}, {15, 5}, {15, 8}, {15, 12}, {20, 15}};
  double angle = ctx.rng.Uniform(-45, 45);
  if (ctx.options.draws.angle_deg) angle = *ctx.options.draws.angle_deg;
  const ImageD blurred = MotionBlurShifts(ToDouble(img), kC[s][0], kC[s][1], angle);
  return ClipTruncate(blurred, 0., 255., 1.);
}

}  // namespace scat::corrupt::internal
