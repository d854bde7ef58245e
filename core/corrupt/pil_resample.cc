// Pillow resampling; see pil_resample.h.
#include "core/corrupt/pil_resample.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace scat::corrupt {
namespace {

constexpr int kPrecisionBits = 32 - 8 - 2;

double BoxFilter(double x) { return (x > -0.5 && x <= 0.5) ? 1.0 : 0.0; }
double Sinc(double x) {
  if (x == 0.0) return 1.0;
  x = x * M_PI;
  return std::sin(x) / x;
}
double LanczosFilter(double x) { return (-3.0 <= x && x < 3.0) ? Sinc(x) * Sinc(x / 3) : 0.0; }

struct Coeffs {
  int ksize = 0;
  std::vector<int> bounds;  // xmin, count per output
  std::vector<int32_t> k;
};

Coeffs Precompute(int in_size, int out_size, PilFilter filter) {
  const double support0 = filter == PilFilter::kBox ? 0.5 : 3.0;
  double (*fn)(double) = filter == PilFilter::kBox ? BoxFilter : LanczosFilter;
  const double scale = double(in_size) / out_size;
  const double filterscale = scale < 1.0 ? 1.0 : scale;
  const double support = support0 * filterscale;
  Coeffs c;
  c.ksize = static_cast<int>(std::ceil(support)) * 2 + 1;
  c.bounds.resize(2 * out_size);
  c.k.assign(size_t(out_size) * c.ksize, 0);
  std::vector<double> kk(c.ksize);
  for (int xx = 0; xx < out_size; ++xx) {
    const double center = (xx + 0.5) * scale;
    const double ss = 1.0 / filterscale;
    int xmin = static_cast<int>(center - support + 0.5);
    if (xmin < 0) xmin = 0;
    int xmax = static_cast<int>(center + support + 0.5);
    if (xmax > in_size) xmax = in_size;
    xmax -= xmin;
    double ww = 0.0;
    for (int x = 0; x < xmax; ++x) {
      kk[x] = fn((x + xmin - center + 0.5) * ss);
      ww += kk[x];
    }
    for (int x = 0; x < xmax; ++x) {
      const double v = ww != 0.0 ? kk[x] / ww : kk[x];
      c.k[size_t(xx) * c.ksize + x] =
          v < 0 ? int32_t(-0.5 + v * (1 << kPrecisionBits)) : int32_t(0.5 + v * (1 << kPrecisionBits));
    }
    c.bounds[2 * xx] = xmin;
    c.bounds[2 * xx + 1] = xmax;
  }
  return c;
}

inline uint8_t Clip8(int64_t in) {
  if (in >= (int64_t(1) << kPrecisionBits << 8)) return 255;
  if (in <= 0) return 0;
  return static_cast<uint8_t>(in >> kPrecisionBits);
}

cv::Mat Horizontal(const cv::Mat& in, int out_w, PilFilter f) {
  const int ch = in.channels();
  const Coeffs c = Precompute(in.cols, out_w, f);
  cv::Mat out(in.rows, out_w, in.type());
  for (int y = 0; y < in.rows; ++y) {
    const uint8_t* p = in.ptr<uint8_t>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int xx = 0; xx < out_w; ++xx) {
      const int xmin = c.bounds[2 * xx], n = c.bounds[2 * xx + 1];
      const int32_t* k = &c.k[size_t(xx) * c.ksize];
      for (int cc = 0; cc < ch; ++cc) {
        int64_t ss = 1 << (kPrecisionBits - 1);
        for (int x = 0; x < n; ++x) ss += int64_t(p[(x + xmin) * ch + cc]) * k[x];
        o[xx * ch + cc] = Clip8(ss);
      }
    }
  }
  return out;
}

cv::Mat Vertical(const cv::Mat& in, int out_h, PilFilter f) {
  const int ch = in.channels();
  const Coeffs c = Precompute(in.rows, out_h, f);
  cv::Mat out(out_h, in.cols, in.type());
  const int row = in.cols * ch;
  for (int yy = 0; yy < out_h; ++yy) {
    const int ymin = c.bounds[2 * yy], n = c.bounds[2 * yy + 1];
    const int32_t* k = &c.k[size_t(yy) * c.ksize];
    uint8_t* o = out.ptr<uint8_t>(yy);
    for (int i = 0; i < row; ++i) {
      int64_t ss = 1 << (kPrecisionBits - 1);
      for (int y = 0; y < n; ++y) ss += int64_t(in.ptr<uint8_t>(y + ymin)[i]) * k[y];
      o[i] = Clip8(ss);
    }
  }
  return out;
}

int Coord(double v) { return v < 0.0 ? -1 : static_cast<int>(v); }

cv::Mat Nearest(const cv::Mat& in, int w, int h) {
  const int ch = in.channels();
  const double a0 = double(in.cols) / w, a4 = double(in.rows) / h;
  std::vector<int> xin(w);
  double xo = a0 * 0.5;
  for (int x = 0; x < w; ++x, xo += a0) xin[x] = std::min(std::max(Coord(xo), 0), in.cols - 1);
  cv::Mat out(h, w, in.type());
  double yo = a4 * 0.5;
  for (int y = 0; y < h; ++y, yo += a4) {
    const uint8_t* p = in.ptr<uint8_t>(std::min(std::max(Coord(yo), 0), in.rows - 1));
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x)
      for (int cc = 0; cc < ch; ++cc) o[x * ch + cc] = p[xin[x] * ch + cc];
  }
  return out;
}

}  // namespace

cv::Mat PilResize(const cv::Mat& in, int width, int height, PilFilter filter) {
  if (filter == PilFilter::kNearest) return Nearest(in, width, height);
  cv::Mat cur = in;
  if (width != in.cols) cur = Horizontal(cur, width, filter);
  if (height != in.rows) cur = Vertical(cur, height, filter);
  return cur.data == in.data ? in.clone() : cur;
}

}  // namespace scat::corrupt
