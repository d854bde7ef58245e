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
};

struct AugmentDraw {
  bool jitter = false;
  double brightness = 1, contrast = 1, saturation = 1, hue = 0;
  // Order of the four adjustments: 0 brightness, 1 contrast, 2 saturation, 3 hue.
  std::array<int, 4> order = {0, 1, 2, 3};
  bool flip = false;
};

AugmentDraw DrawAugment(const AugmentOptions& options, std::mt19937_64& rng);

// In place on a CV_32FC3 RGB image in [0, 1]; each adjustment clamps to [0, 1] as the 8-bit
// reference does. No-op when !draw.jitter.
void ApplyColorJitter(const AugmentDraw& draw, cv::Mat& rgb);

// A per-sample engine from (seed, epoch, index), well mixed (SplitMix64).
std::mt19937_64 SampleRng(uint64_t seed, int64_t epoch, int64_t index);

}  // namespace scat::train
