// The KITTI-C (RoboDepth) corruption suite: 18 corruptions x 5 severities, re-implemented to
// match the original Python code (imagecorruptions v1.1.2 and RoboDepth's own three) for a
// given seed. See docs/corruptions.md for the algorithms, parity and known differences.
//
// Images are 8-bit RGB (CV_8UC3, R first, as the original's PIL/NumPy arrays), any size; the
// result has the input's size and type. Randomness comes from a NumPy-legacy MT19937 stream
// seeded with `seed` at the start of every call, as the reference does
// (`np.random.seed(seed)` before each corruption), so a call is a pure function of
// (image, name, severity, options).
//
// Thread-safety: every function here is thread-safe; calls share no mutable state (frost
// textures are immutable and shared through shared_ptr).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/corrupt/frost_textures.h"
#include "core/util/status.h"

namespace scat::corrupt {

enum class CorruptionGroup { kWeatherLighting, kSensorMovement, kDataProcessing };

// "weather & lighting", "sensor & movement", "data & processing".
const char* GroupName(CorruptionGroup group);

struct CorruptionInfo {
  std::string name;       // e.g. "motion_blur"
  CorruptionGroup group;  // RoboDepth's grouping
  bool deterministic;     // the output does not depend on the seed
};

// All 18, in the column order of RoboDepth's Table 1 (brightness ... jpeg_compression).
const std::vector<CorruptionInfo>& ListCorruptions();

// INVALID_ARGUMENT naming the known corruptions when `name` is not one of them.
StatusOr<CorruptionInfo> FindCorruption(std::string_view name);

// Values that override the random draws the original makes, to reproduce a recorded run
// (stats.json of the reference fixtures records them).
struct RecordedDraws {
  // motion_blur: the uniform(-45, 45) angle; snow: the uniform(-135, -45) angle, in degrees.
  // Default: unset (drawn from the seeded stream).
  std::optional<double> angle_deg;
  // frost: texture index (0-4) and crop offset (row, column) in the rescaled texture.
  // Default: unset (drawn).
  std::optional<int> frost_texture;
  std::optional<int> frost_crop_row;  // Default: unset.
  std::optional<int> frost_crop_col;  // Default: unset.
};

struct CorruptOptions {
  // Seed of the NumPy-legacy RandomState, reset at the start of each call. Default: 42.
  uint32_t seed = 42;
  // Frost textures. Default: null, meaning FrostTextures::Procedural().
  std::shared_ptr<const FrostTextures> frost_textures;
  // Overrides of random draws. Default: none.
  RecordedDraws draws;
};

// Applies corruption `name` at `severity` (1-5) to an 8-bit RGB image.
// INVALID_ARGUMENT for an unknown name, a severity outside 1-5, an empty image, or an image
// that is not 8-bit 3-channel; INTERNAL if OpenCV throws.
StatusOr<cv::Mat> Corrupt(const cv::Mat& rgb, std::string_view name, int severity,
                          const CorruptOptions& options = {});

// KITTI-C's input preparation: Pillow LANCZOS resize of an RGB image to width x height
// (640x192 for KITTI-C). INVALID_ARGUMENT for an empty or non-8-bit-3-channel image.
StatusOr<cv::Mat> ResizeLanczos(const cv::Mat& rgb, int width, int height);

}  // namespace scat::corrupt
