// gaussian_noise, shot_noise, impulse_noise (imagecorruptions v1.1.2), and RoboDepth's
// iso_noise and dark (low_light: gamma-2 rescale, then Poisson-Gaussian noise).
#include <array>
#include <cmath>

#include "core/corrupt/corruption_impl.h"

namespace scat::corrupt::internal {
namespace {

// x <- clip(poisson(x * lam_scale) / lam_scale, 0, 1) * 255 for x in [0, 1], where x takes at
// most 256 distinct values (`key` gives the index of each); per-lambda constants are cached.
void PoissonStep(ImageD& x, const std::vector<uint8_t>& key, const std::array<double, 256>& value,
                 double lam_scale, NumpyRandom& rng) {
  std::array<std::unique_ptr<PoissonSampler>, 256> samplers;
  for (size_t i = 0; i < x.size(); ++i) {
    auto& sp = samplers[key[i]];
    if (!sp) sp = std::make_unique<PoissonSampler>(value[key[i]] * lam_scale);
    const double v = double(sp->Sample(rng)) / lam_scale;
    x.v[i] = std::min(std::max(v, 0.), 1.) * 255;
  }
}

// x <- clip(x / 255. + N(0, sigma), 0, 1) * 255.
void GaussianStep(ImageD& x, double sigma, NumpyRandom& rng) {
  for (double& v : x.v) {
    const double r = v / 255. + rng.Normal(0.0, sigma);
    v = std::min(std::max(r, 0.), 1.) * 255;
  }
}

std::vector<uint8_t> Keys(const cv::Mat& img) {
  const uint8_t* p = img.ptr<uint8_t>(0);
  return std::vector<uint8_t>(p, p + size_t(img.rows) * img.cols * 3);
}

}  // namespace

cv::Mat GaussianNoise(const cv::Mat& img, int s, Context& ctx) {
  static const double kC[5] = {.08, .12, 0.18, 0.26, 0.38};
  ImageD x = ToUnitDouble(img);
  for (double& v : x.v) v = v + ctx.rng.Normal(0.0, kC[s]);
  return ClipTruncate(x, 0., 1., 255.);
}

cv::Mat ShotNoise(const cv::Mat& img, int s, Context& ctx) {
  static const double kC[5] = {60, 25, 12, 5, 3};
  std::array<double, 256> unit;
  for (int k = 0; k < 256; ++k) unit[k] = k / 255.;
  ImageD x(img.rows, img.cols, 3);
  PoissonStep(x, Keys(img), unit, kC[s], ctx.rng);
  return ClipTruncate(x, 0., 255., 1.);
}

cv::Mat ImpulseNoise(const cv::Mat& img, int s, Context& ctx) {
  // skimage's random_noise('s&p') draws from an unseeded Generator, so the original cannot be
  // reproduced; the same distribution is drawn here from the seeded stream: each channel value
  // flips with probability `amount`, to 255 or 0 with probability 1/2 each.
  static const double kC[5] = {.03, .06, .09, 0.17, 0.27};
  cv::Mat out = img.clone();
  uint8_t* p = out.ptr<uint8_t>(0);
  const size_t n = size_t(img.rows) * img.cols * 3;
  for (size_t i = 0; i < n; ++i) {
    const bool flip = ctx.rng.RandomSample() < kC[s];
    const bool salt = ctx.rng.RandomSample() < 0.5;
    if (flip) p[i] = salt ? 255 : 0;
  }
  return out;
}

cv::Mat IsoNoise(const cv::Mat& img, int s, Context& ctx) {
  static const double kC[5] = {.08, .12, 0.18, 0.26, 0.38};
  std::array<double, 256> unit;
  for (int k = 0; k < 256; ++k) unit[k] = k / 255.;
  ImageD x(img.rows, img.cols, 3);
  PoissonStep(x, Keys(img), unit, 25, ctx.rng);
  GaussianStep(x, 0.7 * kC[s], ctx.rng);
  return ClipTruncate(x, 0., 255., 1.);
}

cv::Mat Dark(const cv::Mat& img, int s, Context& ctx) {
  static const double kC[5] = {0.60, 0.50, 0.40, 0.30, 0.20};
  static const double kPoisson[5] = {60, 25, 12, 5, 3};
  static const double kGauss[5] = {.08, .12, 0.18, 0.26, 0.38};
  const auto keys = Keys(img);
  uint8_t lo = 255, hi = 0;
  for (uint8_t k : keys) {
    lo = std::min(lo, k);
    hi = std::max(hi, k);
  }
  const double a = lo / 255., b = hi / 255., c = kC[s];
  // imadjust(x, min, max, 0, c, gamma=2) * 255, then poisson_gaussian_noise's "/ 255.".
  std::array<double, 256> scaled;
  for (int k = 0; k < 256; ++k) {
    // A flat image would divide 0 by 0 (NaN in NumPy, then an error in poisson); map it to 0.
    const double t = b > a ? (k / 255. - a) / (b - a) : 0.0;
    scaled[k] = ((t * t) * (c - 0) + 0) * 255 / 255.;
  }
  ImageD x(img.rows, img.cols, 3);
  PoissonStep(x, keys, scaled, 10 * kPoisson[s], ctx.rng);
  GaussianStep(x, 0.1 * kGauss[s], ctx.rng);
  return ClipTruncate(x, 0., 255., 1.);
}

}  // namespace scat::corrupt::internal
