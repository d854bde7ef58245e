// brightness (skimage HSV), contrast and fog (plasma fractal) of imagecorruptions v1.1.2.
#include <cmath>

#include "core/corrupt/corruption_impl.h"

namespace scat::corrupt::internal {

cv::Mat Brightness(const cv::Mat& img, int s, Context&) {
  static const double kC[5] = {.1, .2, .3, .4, .5};
  const double c = kC[s];
  ImageD x = ToUnitDouble(img);
  for (size_t i = 0; i < x.size(); i += 3) {
    double* p = &x.v[i];
    // skimage.color.rgb2hsv (0.19): later max channels override earlier ones.
    const double v = std::max(std::max(p[0], p[1]), p[2]);
    const double delta = v - std::min(std::min(p[0], p[1]), p[2]);
    double sat = delta == 0. ? 0. : delta / v;
    double h = 0.;
    if (delta != 0.) {
      if (p[0] == v) h = (p[1] - p[2]) / delta;
      if (p[1] == v) h = 2. + (p[2] - p[0]) / delta;
      if (p[2] == v) h = 4. + (p[0] - p[1]) / delta;
      h = std::fmod(h / 6., 1.);
      if (h < 0) h += 1.;
    }
    const double val = std::min(std::max(v + c, 0.), 1.);
    // skimage.color.hsv2rgb
    const double hi_f = std::floor(h * 6);
    const double f = h * 6 - hi_f;
    const double pp = val * (1 - sat);
    const double q = val * (1 - f * sat);
    const double t = val * (1 - (1 - f) * sat);
    const int hi = static_cast<uint8_t>(hi_f) % 6;
    double r = 0, g = 0, b = 0;
    switch (hi) {
      case 0: r = val; g = t; b = pp; break;
      case 1: r = q; g = val; b = pp; break;
      case 2: r = pp; g = val; b = t; break;
      case 3: r = pp; g = q; b = val; break;
      case 4: r = t; g = pp; b = val; break;
      default: r = val; g = pp; b = q; break;
    }
    p[0] = r; p[1] = g; p[2] = b;
  }
  return ClipTruncate(x, 0., 1., 255.);
}

cv::Mat Contrast(const cv::Mat& img, int s, Context&) {
  static const double kC[5] = {0.4, .3, .2, .1, .05};
  const double c = kC[s];
  ImageD x = ToUnitDouble(img);
  // np.mean over axes (0, 1) of an HWC array: NumPy's iterator keeps channels innermost, so
  // each channel is summed sequentially.
  double mean[3] = {0, 0, 0};
  for (size_t i = 0; i < x.size(); i += 3)
    for (int ch = 0; ch < 3; ++ch) mean[ch] += x.v[i + ch];
  const double n = double(x.h) * x.w;
  for (double& m : mean) m /= n;
  for (size_t i = 0; i < x.size(); i += 3)
    for (int ch = 0; ch < 3; ++ch) x.v[i + ch] = (x.v[i + ch] - mean[ch]) * c + mean[ch];
  return ClipTruncate(x, 0., 1., 255.);
}

namespace {

// imagecorruptions' plasma_fractal (diamond-square), float64, `mapsize` a power of two.
std::vector<double> PlasmaFractal(int mapsize, double wibbledecay, NumpyRandom& rng) {
  std::vector<double> m(size_t(mapsize) * mapsize, 0.0);
  auto M = [&](int y, int x) -> double& { return m[size_t(y) * mapsize + x]; };
  int step = mapsize;
  double wibble = 100;
  std::vector<double> a, b, d, u;
  std::vector<int> nx, pv;  // (i + 1) % n and (i - 1) % n, without a division per element
  while (step >= 2) {
    const int n = mapsize / step, h = step / 2;
    nx.resize(n);
    pv.resize(n);
    for (int i = 0; i < n; ++i) {
      nx[i] = i + 1 == n ? 0 : i + 1;
      pv[i] = i == 0 ? n - 1 : i - 1;
    }
    // fillsquares
    a.resize(size_t(n) * n);
    b.resize(size_t(n) * n);
    for (int i = 0; i < n; ++i) {
      const double* r0 = &M(i * step, 0);
      const double* r1 = &M(nx[i] * step, 0);
      for (int j = 0; j < n; ++j) a[size_t(i) * n + j] = r0[j * step] + r1[j * step];
    }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) b[size_t(i) * n + j] = a[size_t(i) * n + j] + a[size_t(i) * n + nx[j]];
    for (int i = 0; i < n; ++i) {
      double* row = &M(h + i * step, h);
      for (int j = 0; j < n; ++j) row[j * step] = b[size_t(i) * n + j] / 4 + wibble * rng.Uniform(-wibble, wibble);
    }
    // filldiamonds
    d.resize(size_t(n) * n);
    u.resize(size_t(n) * n);
    for (int i = 0; i < n; ++i) {
      const double* rd = &M(h + i * step, h);
      const double* ru = &M(i * step, 0);
      for (int j = 0; j < n; ++j) {
        d[size_t(i) * n + j] = rd[j * step];
        u[size_t(i) * n + j] = ru[j * step];
      }
    }
    for (int i = 0; i < n; ++i) {
      double* row = &M(i * step, h);
      const double* di = &d[size_t(i) * n];
      const double* dp = &d[size_t(pv[i]) * n];
      const double* ui = &u[size_t(i) * n];
      for (int j = 0; j < n; ++j) {
        const double ldr = di[j] + dp[j];
        const double lul = ui[j] + ui[nx[j]];
        row[j * step] = (ldr + lul) / 4 + wibble * rng.Uniform(-wibble, wibble);
      }
    }
    for (int i = 0; i < n; ++i) {
      double* row = &M(h + i * step, 0);
      const double* di = &d[size_t(i) * n];
      const double* ui = &u[size_t(i) * n];
      const double* un = &u[size_t(nx[i]) * n];
      for (int j = 0; j < n; ++j) {
        const double tdr = di[j] + di[pv[j]];
        const double tul = ui[j] + un[j];
        row[j * step] = (tdr + tul) / 4 + wibble * rng.Uniform(-wibble, wibble);
      }
    }
    step /= 2;
    wibble /= wibbledecay;
  }
  double mn = m[0];
  for (double v : m) mn = std::min(mn, v);
  for (double& v : m) v -= mn;
  double mx = m[0];
  for (double v : m) mx = std::max(mx, v);
  for (double& v : m) v = v / mx;
  return m;
}

}  // namespace

cv::Mat Fog(const cv::Mat& img, int s, Context& ctx) {
  static const double kC[5][2] = {{1.5, 2}, {2., 2}, {2.5, 1.7}, {2.5, 1.5}, {3., 1.4}};
  const double c0 = kC[s][0], c1 = kC[s][1];
  const int max_side = std::max(std::max(img.rows, img.cols), 3);
  int map_size = 1;
  while (map_size < max_side) map_size *= 2;
  ImageD x = ToUnitDouble(img);
  double max_val = 0;
  for (double v : x.v) max_val = std::max(max_val, v);
  const auto p = PlasmaFractal(map_size, c1, ctx.rng);
  for (int y = 0; y < x.h; ++y)
    for (int xx = 0; xx < x.w; ++xx) {
      const double f = c0 * p[size_t(y) * map_size + xx];
      for (int ch = 0; ch < 3; ++ch) {
        double& v = x.at(y, xx, ch);
        v = (v + f) * max_val / (max_val + c0);
      }
    }
  return ClipTruncate(x, 0., 1., 255.);
}

}  // namespace scat::corrupt::internal
