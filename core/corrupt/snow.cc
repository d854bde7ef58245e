// snow of imagecorruptions v1.1.2: a zoomed, thresholded, motion-blurred N(loc, scale) layer
// added twice (once rotated by 180 degrees) over a brightened image.
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "core/corrupt/corruption_impl.h"

namespace scat::corrupt::internal {

cv::Mat Snow(const cv::Mat& img, int s, Context& ctx) {
  static const double kC[5][7] = {{0.1, 0.3, 3, 0.5, 10, 4, 0.8},
                                  {0.2, 0.3, 2, 0.5, 12, 4, 0.7},
                                  {0.55, 0.3, 4, 0.9, 12, 8, 0.7},
                                  {0.55, 0.3, 4.5, 0.85, 12, 8, 0.65},
                                  {0.55, 0.3, 2.5, 0.85, 12, 12, 0.55}};
  const double* c = kC[s];
  const int H = img.rows, W = img.cols;
  ImageD layer(H, W, 1);
  for (double& v : layer.v) v = ctx.rng.Normal(c[0], c[1]);
  layer = ClippedZoom(layer, c[2]);
  for (double& v : layer.v) v = v < c[3] ? 0 : std::min(std::max(v, 0.), 1.);
  double angle = ctx.rng.Uniform(-135, -45);
  if (ctx.options.draws.angle_deg) angle = *ctx.options.draws.angle_deg;
  const ImageD blurred = MotionBlurShifts(layer, static_cast<int>(c[4]), c[5], angle);
  // np.round(layer * 255).astype(np.uint8) / 255., cropped to H x W.
  std::vector<double> snow(size_t(H) * W);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double r = std::nearbyint(blurred.at(y, x, 0) * 255);
      snow[size_t(y) * W + x] = double(static_cast<uint8_t>(static_cast<int>(r))) / 255.;
    }
  // float32 image part, as NumPy computes it.
  // np.float32 array / 255. stays float32 in NumPy 1.x.
  cv::Mat xf(H, W, CV_32FC3);
  for (int y = 0; y < H; ++y) {
    const uint8_t* p = img.ptr<uint8_t>(y);
    float* q = xf.ptr<float>(y);
    for (int i = 0; i < W * 3; ++i) q[i] = float(p[i]) / 255.f;
  }
  cv::Mat gray;
  cv::cvtColor(xf, gray, cv::COLOR_RGB2GRAY);
  const float c6 = static_cast<float>(c[6]), c6m = static_cast<float>(1 - c[6]);
  cv::Mat out(H, W, CV_8UC3);
  for (int y = 0; y < H; ++y) {
    const float* xp = xf.ptr<float>(y);
    const float* gp = gray.ptr<float>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < W; ++x) {
      const float g = gp[x] * 1.5f + 0.5f;
      const double add = snow[size_t(y) * W + x];
      const double add_rot = snow[size_t(H - 1 - y) * W + (W - 1 - x)];
      for (int ch = 0; ch < 3; ++ch) {
        const float v = xp[3 * x + ch];
        const float b = c6 * v + c6m * std::max(v, g);
        const double r = (double(b) + add) + add_rot;
        o[3 * x + ch] = static_cast<uint8_t>(std::min(std::max(r, 0.), 1.) * 255);
      }
    }
  }
  return out;
}

}  // namespace scat::corrupt::internal
