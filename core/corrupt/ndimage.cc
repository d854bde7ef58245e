// scipy.ndimage re-implementations; see ndimage.h.
#include "core/corrupt/ndimage.h"

#include <cmath>

namespace scat::corrupt {

double NumpyPairwiseSum(const double* a, size_t n) {
  if (n < 8) {
    double res = 0.;
    for (size_t i = 0; i < n; ++i) res += a[i];
    return res;
  }
  if (n <= 128) {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    size_t i = 8;
    for (; i < n - (n % 8); i += 8)
      for (int j = 0; j < 8; ++j) r[j] += a[i + j];
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  size_t n2 = n / 2;
  n2 -= n2 % 8;
  return NumpyPairwiseSum(a, n2) + NumpyPairwiseSum(a + n2, n - n2);
}

namespace {

int ExtendIndex(int i, int n, BorderMode mode) {
  if (i >= 0 && i < n) return i;
  if (n == 1) return 0;
  switch (mode) {
    case BorderMode::kNearest:
      return i < 0 ? 0 : n - 1;
    case BorderMode::kReflect: {  // d c b a | a b c d | d c b a
      const int p = 2 * n;
      int k = i % p;
      if (k < 0) k += p;
      return k < n ? k : p - 1 - k;
    }
    case BorderMode::kMirror: {  // d c b | a b c d | c b a
      const int p = 2 * n - 2;
      int k = i % p;
      if (k < 0) k += p;
      return k < n ? k : p - k;
    }
  }
  return 0;
}

std::vector<double> GaussianKernel(double sigma, double truncate) {
  const int radius = static_cast<int>(truncate * sigma + 0.5);
  const double sigma2 = sigma * sigma;
  std::vector<double> k(2 * radius + 1);
  for (int x = -radius; x <= radius; ++x) k[x + radius] = std::exp(-0.5 / sigma2 * double(x * x));
  const double sum = NumpyPairwiseSum(k.data(), k.size());
  for (double& v : k) v = v / sum;
  return k;
}

// scipy's correlate1d for a symmetric kernel, along a line of n samples with stride `stride`.
void CorrelateLine(const double* in, double* out, int n, size_t stride, const std::vector<double>& k,
                   BorderMode mode, std::vector<double>& buf) {
  const int r = static_cast<int>(k.size() / 2);
  buf.resize(n + 2 * r);
  for (int i = -r; i < n + r; ++i) buf[i + r] = in[size_t(ExtendIndex(i, n, mode)) * stride];
  const double* fw = k.data() + r;
  for (int i = 0; i < n; ++i) {
    const double* l = buf.data() + r + i;
    double acc = l[0] * fw[0];
    for (int jj = -r; jj < 0; ++jj) acc += (l[jj] + l[-jj]) * fw[jj];
    out[size_t(i) * stride] = acc;
  }
}

}  // namespace

ImageD GaussianFilter(const ImageD& in, double sigma_rows, double sigma_cols, BorderMode mode,
                      double truncate) {
  ImageD cur = in;
  std::vector<double> buf;
  if (sigma_rows > 1e-15) {
    const auto k = GaussianKernel(sigma_rows, truncate);
    ImageD out(in.h, in.w, in.c);
    const size_t stride = size_t(in.w) * in.c;
    for (int x = 0; x < in.w; ++x)
      for (int ch = 0; ch < in.c; ++ch)
        CorrelateLine(&cur.at(0, x, ch), &out.at(0, x, ch), in.h, stride, k, mode, buf);
    cur = std::move(out);
  }
  if (sigma_cols > 1e-15) {
    const auto k = GaussianKernel(sigma_cols, truncate);
    ImageD out(in.h, in.w, in.c);
    for (int y = 0; y < in.h; ++y)
      for (int ch = 0; ch < in.c; ++ch)
        CorrelateLine(&cur.at(y, 0, ch), &out.at(y, 0, ch), in.w, in.c, k, mode, buf);
    cur = std::move(out);
  }
  return cur;
}

namespace {
struct Tap {
  int i0, i1;
  double w0, w1;
};

// Order-1 taps for `zoom` (mode 'constant': taps past the edge read cval 0).
std::vector<Tap> ZoomTaps(int in_n, int out_n) {
  const double zoom = out_n > 1 ? double(in_n - 1) / double(out_n - 1) : 1.0;
  std::vector<Tap> taps(out_n);
  for (int k = 0; k < out_n; ++k) {
    const double cc = double(k) * zoom;
    const int start = static_cast<int>(std::floor(cc));
    const double t = cc - start;
    Tap tp{start, start + 1, 1.0 - t, t};
    if (tp.i1 >= in_n) { tp.i1 = in_n - 1; tp.w1 = 0.0; }
    if (tp.i0 >= in_n) { tp.i0 = in_n - 1; tp.w0 = 0.0; }
    taps[k] = tp;
  }
  return taps;
}
}  // namespace

template <typename T>
FloatImage<T> ZoomLinear(const FloatImage<T>& in, double zoom) {
  const int oh = static_cast<int>(std::nearbyint(in.h * zoom));
  const int ow = static_cast<int>(std::nearbyint(in.w * zoom));
  const auto ty = ZoomTaps(in.h, oh), tx = ZoomTaps(in.w, ow);
  FloatImage<T> out(oh, ow, in.c);
  for (int y = 0; y < oh; ++y) {
    const Tap& a = ty[y];
    for (int x = 0; x < ow; ++x) {
      const Tap& b = tx[x];
      for (int ch = 0; ch < in.c; ++ch) {
        // SciPy accumulates the tensor-product taps, last axis innermost.
        double v = 0.0;
        v += double(in.at(a.i0, b.i0, ch)) * (a.w0 * b.w0);
        v += double(in.at(a.i0, b.i1, ch)) * (a.w0 * b.w1);
        v += double(in.at(a.i1, b.i0, ch)) * (a.w1 * b.w0);
        v += double(in.at(a.i1, b.i1, ch)) * (a.w1 * b.w1);
        out.at(y, x, ch) = static_cast<T>(v);
      }
    }
  }
  return out;
}
template ImageD ZoomLinear(const ImageD&, double);
template ImageF ZoomLinear(const ImageF&, double);

namespace {
// Half-sample reflection of a continuous coordinate into [-0.5, n - 0.5], then order-1 taps
// with the edge sample repeated.
Tap ReflectTap(double c, int n) {
  if (n == 1) return {0, 0, 1.0, 0.0};
  const double p = 2.0 * n;
  double m = std::fmod(c + 0.5, p);
  if (m < 0) m += p;
  if (m >= n) m = p - m;
  m -= 0.5;
  const int start = static_cast<int>(std::floor(m));
  const double t = m - start;
  return {std::min(std::max(start, 0), n - 1), std::min(std::max(start + 1, 0), n - 1), 1.0 - t, t};
}
}  // namespace

ImageF MapCoordinatesReflect(const ImageF& in, const std::vector<double>& rows,
                             const std::vector<double>& cols) {
  ImageF out(in.h, in.w, in.c);
  for (int y = 0; y < in.h; ++y)
    for (int x = 0; x < in.w; ++x) {
      const size_t i = size_t(y) * in.w + x;
      const Tap a = ReflectTap(rows[i], in.h), b = ReflectTap(cols[i], in.w);
      for (int ch = 0; ch < in.c; ++ch) {
        double v = 0.0;
        v += double(in.at(a.i0, b.i0, ch)) * (a.w0 * b.w0);
        v += double(in.at(a.i0, b.i1, ch)) * (a.w0 * b.w1);
        v += double(in.at(a.i1, b.i0, ch)) * (a.w1 * b.w0);
        v += double(in.at(a.i1, b.i1, ch)) * (a.w1 * b.w1);
        out.at(y, x, ch) = static_cast<float>(v);
      }
    }
  return out;
}

}  // namespace scat::corrupt
