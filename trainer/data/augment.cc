#include "trainer/data/augment.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace scat::train {

AugmentDraw DrawAugment(const AugmentOptions& o, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  AugmentDraw d;
  d.jitter = u01(rng) < o.color_jitter_prob;
  // Always draw the same number of values, so one option does not shift the others' draws.
  d.brightness = uniform(1 - o.brightness, 1 + o.brightness);
  d.contrast = uniform(1 - o.contrast, 1 + o.contrast);
  d.saturation = uniform(1 - o.saturation, 1 + o.saturation);
  d.hue = uniform(-o.hue, o.hue);
  std::shuffle(d.order.begin(), d.order.end(), rng);
  d.flip = u01(rng) < o.flip_prob;
  // The camera look: drawn only when some of it is on, after everything above.
  if (o.grayscale_prob > 0 || o.channel_shuffle_prob > 0 || o.gamma > 0 || o.blur_prob > 0 || o.noise_prob > 0) {
    d.grayscale = u01(rng) < o.grayscale_prob;
    if (u01(rng) < o.channel_shuffle_prob) std::shuffle(d.channels.begin(), d.channels.end(), rng);
    d.gamma = uniform(1 - o.gamma, 1 + o.gamma);
    const bool blur = u01(rng) < o.blur_prob;
    const double sigma = uniform(0.3, std::max(0.3, o.blur_sigma_max));
    d.blur_sigma = blur ? sigma : 0;
    const bool noise = u01(rng) < o.noise_prob;
    const double std = uniform(0, o.noise_std_max);
    d.noise_std = noise ? std : 0;
    d.noise_seed = rng();
    d.look = d.grayscale || d.channels != std::array<int, 3>{0, 1, 2} || d.gamma != 1 || d.blur_sigma > 0 ||
             d.noise_std > 0;
  }
  return d;
}

namespace {

void Clamp01(cv::Mat& m) {
  cv::max(m, 0.0, m);
  cv::min(m, 1.0, m);
}

// ITU-R 601 luma, as PIL's "L" conversion.
cv::Mat Gray(const cv::Mat& rgb) {
  cv::Mat gray;
  cv::transform(rgb, gray, cv::Matx13f(0.299f, 0.587f, 0.114f));
  return gray;
}

void Blend(cv::Mat& rgb, const cv::Mat& other3, double factor) {
  cv::addWeighted(rgb, factor, other3, 1 - factor, 0.0, rgb);
  Clamp01(rgb);
}

void AdjustHue(cv::Mat& rgb, double shift) {
  cv::Mat hsv;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);  // float: H in [0, 360)
  const float deg = static_cast<float>(shift * 360.0);
  for (int y = 0; y < hsv.rows; ++y) {
    auto* p = hsv.ptr<cv::Vec3f>(y);
    for (int x = 0; x < hsv.cols; ++x) {
      float h = p[x][0] + deg;
      h -= 360.0f * std::floor(h / 360.0f);
      p[x][0] = h;
    }
  }
  cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
  Clamp01(rgb);
}

}  // namespace

void ApplyColorJitter(const AugmentDraw& d, cv::Mat& rgb) {
  if (!d.jitter) return;
  for (int op : d.order) {
    switch (op) {
      case 0:
        rgb *= d.brightness;
        Clamp01(rgb);
        break;
      case 1: {
        const double mean = cv::mean(Gray(rgb))[0];
        Blend(rgb, cv::Mat(rgb.size(), CV_32FC3, cv::Scalar::all(mean)), d.contrast);
        break;
      }
      case 2: {
        cv::Mat gray3;
        cv::cvtColor(Gray(rgb), gray3, cv::COLOR_GRAY2RGB);
        Blend(rgb, gray3, d.saturation);
        break;
      }
      case 3:
        AdjustHue(rgb, d.hue);
        break;
    }
  }
}

void ApplyCameraLook(const AugmentDraw& d, int frame, cv::Mat& rgb) {
  if (!d.look) return;
  if (d.gamma != 1) {
    cv::max(rgb, 0.0, rgb);
    cv::pow(rgb, d.gamma, rgb);
  }
  if (d.grayscale) {
    cv::cvtColor(Gray(rgb), rgb, cv::COLOR_GRAY2RGB);
  } else if (d.channels != std::array<int, 3>{0, 1, 2}) {
    std::vector<cv::Mat> in, out(3);
    cv::split(rgb, in);
    for (int c = 0; c < 3; ++c) out[c] = in[d.channels[c]];
    cv::merge(out, rgb);
  }
  if (d.blur_sigma > 0) cv::GaussianBlur(rgb, rgb, cv::Size(0, 0), d.blur_sigma);
  if (d.noise_std > 0) {
    cv::Mat noise(rgb.size(), rgb.type());
    cv::RNG rng(d.noise_seed + static_cast<uint64_t>(frame) * 0x9e3779b97f4a7c15ULL);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, d.noise_std);
    rgb += noise;
  }
  Clamp01(rgb);
}

std::mt19937_64 SampleRng(uint64_t seed, int64_t epoch, int64_t index) {
  auto mix = [](uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  uint64_t h = mix(seed);
  h = mix(h ^ static_cast<uint64_t>(epoch));
  h = mix(h ^ static_cast<uint64_t>(index));
  return std::mt19937_64(h);
}

}  // namespace scat::train
