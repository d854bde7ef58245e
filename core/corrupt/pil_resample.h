// Pillow's (9.x) `Image.resize` for 8-bit images, re-implemented from its published
// algorithm: separable convolution with per-output-pixel normalised filter taps in fixed point
// (22 fractional bits), horizontal pass first; and NEAREST through Pillow's affine scaler.
// KITTI-C resizes frames with LANCZOS and pixelate uses BOX down / NEAREST up.
//
// Thread-safety: pure functions.
#pragma once

#include <opencv2/core.hpp>

namespace scat::corrupt {

enum class PilFilter { kNearest, kBox, kLanczos };

// Resizes an 8-bit image (any channel count) to width x height. REQUIRES: both > 0.
cv::Mat PilResize(const cv::Mat& in, int width, int height, PilFilter filter);

}  // namespace scat::corrupt
