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

}  // namespace

ImageD GaussianFilter(const ImageD& in, double sigma_rows, double sigma_cols, BorderMode mode,
                      double truncate) {
  const bool rows = sigma_rows > 1e-15, cols = sigma_cols > 1e-15;
  if (!rows && !cols) return in;
  ImageD cur;
  std::vector<double> buf;
  if (rows) {
    // Row-wise, but each output value sums exactly as correlate1d along the column does.
    const auto k = GaussianKernel(sigma_rows, truncate);
    const int r = static_cast<int>(k.size() / 2);
    const double* fw = k.data() + r;
    ImageD out(in.h, in.w, in.c);
    const size_t row = size_t(in.w) * in.c;
    for (int y = 0; y < in.h; ++y) {
      double* o = &out.v[size_t(y) * row];
      const double* c0 = &in.v[size_t(y) * row];
      for (size_t i = 0; i < row; ++i) o[i] = c0[i] * fw[0];
      for (int jj = -r; jj < 0; ++jj) {
        const double* a = &in.v[size_t(ExtendIndex(y + jj, in.h, mode)) * row];
        const double* b = &in.v[size_t(ExtendIndex(y - jj, in.h, mode)) * row];
        const double wgt = fw[jj];
        for (size_t i = 0; i < row; ++i) o[i] += (a[i] + b[i]) * wgt;
      }
    }
    cur = std::move(out);
  }
  if (cols) {
    const ImageD& src_img = rows ? cur : in;
    const auto k = GaussianKernel(sigma_cols, truncate);
    const int r = static_cast<int>(k.size() / 2);
    const double* fw = k.data() + r;
    ImageD out(in.h, in.w, in.c);
    const int c = in.c;
    const size_t row = size_t(in.w) * c;
    buf.resize(size_t(in.w + 2 * r) * c);
    for (int y = 0; y < in.h; ++y) {
      const double* src = &src_img.v[size_t(y) * row];
      for (int x = -r; x < in.w + r; ++x)
        for (int ch = 0; ch < c; ++ch) buf[size_t(x + r) * c + ch] = src[size_t(ExtendIndex(x, in.w, mode)) * c + ch];
      const double* e = buf.data() + size_t(r) * c;
      double* o = &out.v[size_t(y) * row];
      for (size_t i = 0; i < row; ++i) o[i] = e[i] * fw[0];
      for (int jj = -r; jj < 0; ++jj) {
        const double* a = e + ptrdiff_t(jj) * c;
        const double* b = e - ptrdiff_t(jj) * c;
        const double wgt = fw[jj];
        for (size_t i = 0; i < row; ++i) o[i] += (a[i] + b[i]) * wgt;
      }
    }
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

template <typename T, int C>
void ZoomRows(const FloatImage<T>& in, FloatImage<T>& out, const std::vector<Tap>& ty, const std::vector<Tap>& tx) {
  const size_t irow = size_t(in.w) * C;
  for (int y = 0; y < out.h; ++y) {
    const Tap& a = ty[y];
    const T* r0 = in.v.data() + size_t(a.i0) * irow;
    const T* r1 = in.v.data() + size_t(a.i1) * irow;
    T* o = out.v.data() + size_t(y) * out.w * C;
    for (int x = 0; x < out.w; ++x) {
      const Tap& b = tx[x];
      // SciPy accumulates the tensor-product taps, last axis innermost, from 0.
      const double c00 = a.w0 * b.w0, c01 = a.w0 * b.w1, c10 = a.w1 * b.w0, c11 = a.w1 * b.w1;
      const T *p00 = r0 + b.i0 * C, *p01 = r0 + b.i1 * C, *p10 = r1 + b.i0 * C, *p11 = r1 + b.i1 * C;
      for (int ch = 0; ch < C; ++ch) {
        double v = double(p00[ch]) * c00;
        v += double(p01[ch]) * c01;
        v += double(p10[ch]) * c10;
        v += double(p11[ch]) * c11;
        o[x * C + ch] = static_cast<T>(v);
      }
    }
  }
}

template <typename T>
FloatImage<T> ZoomLinear(const FloatImage<T>& in, double zoom, int max_h, int max_w) {
  const int oh = static_cast<int>(std::nearbyint(in.h * zoom));
  const int ow = static_cast<int>(std::nearbyint(in.w * zoom));
  auto ty = ZoomTaps(in.h, oh), tx = ZoomTaps(in.w, ow);
  if (max_h >= 0 && max_h < oh) ty.resize(max_h);
  if (max_w >= 0 && max_w < ow) tx.resize(max_w);
  FloatImage<T> out(int(ty.size()), int(tx.size()), in.c);
  if (in.c == 3) {
    ZoomRows<T, 3>(in, out, ty, tx);
  } else if (in.c == 1) {
    ZoomRows<T, 1>(in, out, ty, tx);
  } else {
    for (int y = 0; y < out.h; ++y)
      for (int x = 0; x < out.w; ++x) {
        const Tap &a = ty[y], &b = tx[x];
        for (int ch = 0; ch < in.c; ++ch) {
          double v = double(in.at(a.i0, b.i0, ch)) * (a.w0 * b.w0);
          v += double(in.at(a.i0, b.i1, ch)) * (a.w0 * b.w1);
          v += double(in.at(a.i1, b.i0, ch)) * (a.w1 * b.w0);
          v += double(in.at(a.i1, b.i1, ch)) * (a.w1 * b.w1);
          out.at(y, x, ch) = static_cast<T>(v);
        }
      }
  }
  return out;
}
template ImageD ZoomLinear(const ImageD&, double, int, int);
template ImageF ZoomLinear(const ImageF&, double, int, int);

namespace {
// Half-sample reflection of a continuous coordinate into [-0.5, n - 0.5], then order-1 taps
// with the edge sample repeated.
Tap ReflectTap(double c, int n) {
  if (n == 1) return {0, 0, 1.0, 0.0};
  if (c >= 0 && c <= n - 1) {
    const int start = static_cast<int>(c);
    const double t = c - start;
    return {start, std::min(start + 1, n - 1), 1.0 - t, t};
  }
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
