// Internal interface between the corruption registry (corruption.cc) and the per-family
// implementations (*_corruptions.cc, frost.cc, snow.cc, motion_blur.cc). Not a public header.
//
// Each function takes a validated 8-bit RGB image and severity index s in 0..4, draws from
// `rng` in the same order as the original, and returns the 8-bit result.
//
// Thread-safety: pure functions of their arguments.
#pragma once

#include <opencv2/core.hpp>

#include "core/corrupt/corruption.h"
#include "core/corrupt/float_image.h"
#include "core/corrupt/numpy_random.h"

namespace scat::corrupt::internal {

struct Context {
  NumpyRandom& rng;
  const CorruptOptions& options;
};

// weather & lighting
cv::Mat Brightness(const cv::Mat& x, int s, Context& ctx);
cv::Mat Dark(const cv::Mat& x, int s, Context& ctx);
cv::Mat Fog(const cv::Mat& x, int s, Context& ctx);
StatusOr<cv::Mat> Frost(const cv::Mat& x, int s, Context& ctx);
cv::Mat Snow(const cv::Mat& x, int s, Context& ctx);
cv::Mat Contrast(const cv::Mat& x, int s, Context& ctx);
// sensor & movement
cv::Mat DefocusBlur(const cv::Mat& x, int s, Context& ctx);
cv::Mat GlassBlur(const cv::Mat& x, int s, Context& ctx);
cv::Mat MotionBlur(const cv::Mat& x, int s, Context& ctx);
cv::Mat ZoomBlur(const cv::Mat& x, int s, Context& ctx);
cv::Mat ElasticTransform(const cv::Mat& x, int s, Context& ctx);
cv::Mat ColorQuant(const cv::Mat& x, int s, Context& ctx);
// data & processing
cv::Mat GaussianNoise(const cv::Mat& x, int s, Context& ctx);
cv::Mat ImpulseNoise(const cv::Mat& x, int s, Context& ctx);
cv::Mat ShotNoise(const cv::Mat& x, int s, Context& ctx);
cv::Mat IsoNoise(const cv::Mat& x, int s, Context& ctx);
cv::Mat Pixelate(const cv::Mat& x, int s, Context& ctx);
StatusOr<cv::Mat> JpegCompression(const cv::Mat& x, int s, Context& ctx);

// imagecorruptions' `_motion_blur`: a half-Gaussian kernel of `radius` along `angle_deg`,
// applied as a weighted sum of edge-replicating shifts. Works on any channel count.
ImageD MotionBlurShifts(const ImageD& x, int radius, double sigma, double angle_deg);

// imagecorruptions v1.1.2's `clipped_zoom`: centre crop of ceil(H/z) x ceil(W/z), zoomed by z
// with order-1 splines (the result may be a little larger than H x W; callers crop, which
// `crop_to_input` does directly).
template <typename T>
FloatImage<T> ClippedZoom(const FloatImage<T>& x, double z, bool crop_to_input = false);

// `np.arange(start, stop, step)` for floats, as NumPy computes it.
std::vector<double> NumpyArange(double start, double stop, double step);

}  // namespace scat::corrupt::internal
