// The few scipy.ndimage operations the corruptions use, re-implemented to give the same
// numbers as SciPy 1.10: `gaussian_filter` (separable, per-axis kernels normalised with NumPy's
// pairwise sum, symmetric accumulation as in `correlate1d`), `zoom` with order 1 and
// `map_coordinates` with order 1 and mode 'reflect' (including SciPy's mirror mapping of the
// spline's out-of-range taps).
//
// Thread-safety: pure functions.
#pragma once

#include <vector>

#include "core/corrupt/float_image.h"

namespace scat::corrupt {

enum class BorderMode { kNearest, kReflect, kMirror };

// NumPy's pairwise summation of a contiguous array (as `np.sum` of a 1-D float64 array).
double NumpyPairwiseSum(const double* a, size_t n);

// `scipy.ndimage.gaussian_filter` on axes 0 (rows) and 1 (columns), each skipped when its sigma
// is 0; channels are never mixed. Returns float64.
ImageD GaussianFilter(const ImageD& in, double sigma_rows, double sigma_cols, BorderMode mode,
                      double truncate);

// `scipy.ndimage.zoom(img, (z, z, 1), order=1)`: output size round(H*z) x round(W*z), or only
// its top-left max_h x max_w part when those are >= 0 (what `[:H, :W]` keeps).
template <typename T>
FloatImage<T> ZoomLinear(const FloatImage<T>& in, double zoom, int max_h = -1, int max_w = -1);

// `map_coordinates(img, [rows, cols, ch], order=1, mode='reflect')` with per-pixel row and column
// coordinates (size H*W, row-major), the same for every channel.
ImageF MapCoordinatesReflect(const ImageF& in, const std::vector<double>& rows,
                             const std::vector<double>& cols);

}  // namespace scat::corrupt
