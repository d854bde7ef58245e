// Monodepth2's training augmentation (REFERENCE §2): with probability 0.5 a colour jitter
// (brightness, contrast, saturation factors in [0.8, 1.2], hue shift in [−0.1, 0.1], applied
// in a random order as torchvision's ColorJitter does) with the same draw on every frame of a
// sample, and with probability 0.5 a horizontal flip of every frame. The jittered frames only
// feed the networks; the loss compares the un-jittered ones.
//
// Draws come from a caller-seeded engine, so a sample's augmentation depends only on
// (seed, epoch, index): the same whatever thread loads it, and again after a resume.
//
// Thread-safety: pure functions.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <random>

namespace scat::train {

struct AugmentOptions {
  // Probability of the colour jitter. Default: 0.5.
  double color_jitter_prob = 0.5;
  // Factor ranges [1 − x, 1 + x]. Defaults: 0.2 each.
  double brightness = 0.2;
  double contrast = 0.2;
  double saturation = 0.2;
  // Hue shift range [−x, x] in turns (1 = 360°). Default: 0.1.
  double hue = 0.1;
  // Probability of the horizontal flip. Default: 0.5.
  double flip_prob = 0.5;

  // The camera look (not Monodepth2's; all off by default, and then nothing more is drawn,
  // so existing runs see the same draws): cues that do not carry over from a renderer to a
  // real camera are taken away or varied, for sim-to-real training on TinyCity.
  // Probability of replacing the colours by their luma (ITU-R 601). Default: 0.
  double grayscale_prob = 0;
  // Probability of a random permutation of the three channels. Default: 0.
  double channel_shuffle_prob = 0;
  // Gamma exponent drawn in [1 − x, 1 + x] (every sample, when x > 0). Default: 0.
  double gamma = 0;
  // Probability of a Gaussian blur of σ drawn in [0.3, blur_sigma_max] pixels. Defaults: 0, 1.5.
  double blur_prob = 0;
  double blur_sigma_max = 1.5;
  // Probability of additive Gaussian noise of σ drawn in [0, noise_std_max] (of 1), fresh per
  // frame. Defaults: 0, 0.04.
  double noise_prob = 0;
  double noise_std_max = 0.04;
};

struct AugmentDraw {
  bool jitter = false;
  double brightness = 1, contrast = 1, saturation = 1, hue = 0;
  // Order of the four adjustments: 0 brightness, 1 contrast, 2 saturation, 3 hue.
  std::array<int, 4> order = {0, 1, 2, 3};
  bool flip = false;
  // The camera look (AugmentOptions' second part); `look` is whether any of it applies.
  bool look = false;
  bool grayscale = false;
  std::array<int, 3> channels = {0, 1, 2};  // output channel c takes input channels[c]
  double gamma = 1, blur_sigma = 0, noise_std = 0;
  uint64_t noise_seed = 0;
};

AugmentDraw DrawAugment(const AugmentOptions& options, std::mt19937_64& rng);

// In place on a CV_32FC3 RGB image in [0, 1]; each adjustment clamps to [0, 1] as the 8-bit
// reference does. No-op when !draw.jitter.
void ApplyColorJitter(const AugmentDraw& draw, cv::Mat& rgb);

// In place on a CV_32FC3 image in [0, 1], after the colour jitter: gamma, grayscale, channel
// permutation, blur, then noise (seeded by draw.noise_seed and `frame`, so each frame of a
// sample gets its own). No-op when !draw.look.
void ApplyCameraLook(const AugmentDraw& draw, int frame, cv::Mat& rgb);

// A per-sample engine from (seed, epoch, index), well mixed (SplitMix64).
std::mt19937_64 SampleRng(uint64_t seed, int64_t epoch, int64_t index);

}  // namespace scat::train
