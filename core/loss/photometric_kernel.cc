#include "core/loss/photometric_kernel.h"

#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/util/cpu_dispatch.h"

namespace scat::loss::kernel {
namespace {

// The constants as LibTorch applies them: double scalars rounded to float.
constexpr float kC1 = static_cast<float>(0.01 * 0.01);
constexpr float kC2 = static_cast<float>(0.03 * 0.03);

// Source index of row (or column) k of a plane of n padded by reflection by 1.
inline int64_t Reflect(int64_t k, int64_t n) {
  const int64_t i = k - 1;
  return i < 0 ? -i : (i >= n ? 2 * n - 2 - i : i);
}

// Row k (0 ≤ k ≤ h + 1) of the reflection-padded plane: w + 2 values.
SCAT_ALWAYS_INLINE void PaddedRow(const float* plane, int64_t h, int64_t w, int64_t k, float* out) {
  const float* src = plane + Reflect(k, h) * w;
  out[0] = src[1];
  std::memcpy(out + 1, src, static_cast<size_t>(w) * sizeof(float));
  out[w + 1] = src[w - 2];
}

// One output row of the 3x3 window mean of padded rows r0..r2, in avg_pool2d's order.
SCAT_ALWAYS_INLINE void WindowMeanRow(const float* r0, const float* r1, const float* r2, int64_t w, float* out) {
  for (int64_t j = 0; j < w; ++j) {
    float s = r0[j];
    s += r0[j + 1];
    s += r0[j + 2];
    s += r1[j];
    s += r1[j + 1];
    s += r1[j + 2];
    s += r2[j];
    s += r2[j + 1];
    s += r2[j + 2];
    out[j] = s / 9.0f;
  }
}

// out[l] = r[l] + r[l + n] + r[l + 2n] for l < n: sums down three rows of n.
SCAT_ALWAYS_INLINE void ColumnSums(const float* __restrict r, int64_t n, float* __restrict out) {
  const float* r1 = r + n;
  const float* r2 = r + 2 * n;
  for (int64_t l = 0; l < n; ++l) out[l] = r[l] + r1[l] + r2[l];
}

// For one output row: dL/d(window mean of x, of x², of xy) from dL/d(SSIM error) = g · scale.
SCAT_ALWAYS_INLINE void WindowMeanGradients(const float* __restrict mu, const float* __restrict exx,
                                     const float* __restrict exy, const float* __restrict ymu,
                                     const float* __restrict ymu_sq, const float* __restrict ysig,
                                     const float* __restrict g, float scale, int64_t w, float* __restrict ga,
                                     float* __restrict gb, float* __restrict gc) {
  for (int64_t j = 0; j < w; ++j) {
    const float mu_x = mu[j], mu_y = ymu[j];
    const float sigma_x = exx[j] - mu_x * mu_x;
    const float sigma_xy = exy[j] - mu_x * mu_y;
    const float a1 = 2.0f * mu_x * mu_y + kC1, a2 = 2.0f * sigma_xy + kC2;
    const float b1 = mu_x * mu_x + ymu_sq[j] + kC1, b2 = sigma_x + ysig[j] + kC2;
    const float num = a1 * a2, den = b1 * b2;
    const float v = (1.0f - num / den) / 2.0f;
    // clamp passes the gradient on [0, 1], ends included (as LibTorch's clamp).
    const float gs = g[j] * scale;
    float gv = v < 0.0f ? 0.0f : gs;
    gv = v > 1.0f ? 0.0f : gv;
    const float g_num = -0.5f * gv / den;
    const float g_den = 0.5f * gv * num / (den * den);
    const float g_mu = 2.0f * (g_num * mu_y * a2 + g_den * mu_x * b2);
    const float g_sxx = g_den * b1, g_sxy = 2.0f * g_num * a1;
    ga[j] = g_mu - 2.0f * mu_x * g_sxx - mu_y * g_sxy;
    gb[j] = g_sxx;
    gc[j] = g_sxy;
  }
}

// The window statistics of x for one output row i of one plane: mean, E[x²], E[xy].
struct RowStats {
  explicit RowStats(int64_t w) : buf(static_cast<size_t>(9 * (w + 2) + 3 * w)) {}
  std::vector<float> buf;
  float* x(int t, int64_t w) { return buf.data() + t * (w + 2); }
  float* xx(int t, int64_t w) { return buf.data() + (3 + t) * (w + 2); }
  float* xy(int t, int64_t w) { return buf.data() + (6 + t) * (w + 2); }
  float* mu(int64_t w) { return buf.data() + 9 * (w + 2); }
  float* exx(int64_t w) { return mu(w) + w; }
  float* exy(int64_t w) { return mu(w) + 2 * w; }

  SCAT_ALWAYS_INLINE void Compute(const float* x_plane, const float* y_padded, int64_t h, int64_t w, int64_t i) {
    for (int t = 0; t < 3; ++t) {
      float* xr = x(t, w);
      PaddedRow(x_plane, h, w, i + t, xr);
      const float* yr = y_padded + (i + t) * (w + 2);
      float* sq = xx(t, w);
      float* pr = xy(t, w);
      for (int64_t j = 0; j < w + 2; ++j) {
        sq[j] = xr[j] * xr[j];
        pr[j] = xr[j] * yr[j];
      }
    }
    WindowMeanRow(x(0, w), x(1, w), x(2, w), w, mu(w));
    WindowMeanRow(xx(0, w), xx(1, w), xx(2, w), w, exx(w));
    WindowMeanRow(xy(0, w), xy(1, w), xy(2, w), w, exy(w));
  }
};

struct Shape {
  int64_t n, c, h, w;
  int64_t plane() const { return h * w; }
  int64_t padded_plane() const { return (h + 2) * (w + 2); }
};

Shape ShapeOf(const torch::Tensor& x) { return {x.size(0), x.size(1), x.size(2), x.size(3)}; }

// Raw planes of one call.
struct Job {
  Shape s;
  const float *x, *yi, *yp, *ymu, *ymu_sq, *ysig;
  const float* grad = nullptr;  // backward: dL/dE (N, 1, H, W)
  float* out;                   // forward: E (N, 1, H, W); backward: dL/dx (N, C, H, W), zeroed
  double ssim_weight;
};

Job MakeJob(const torch::Tensor& x, const TargetPlanes& y, double ssim_weight, torch::Tensor& out) {
  return {ShapeOf(x),
          x.data_ptr<float>(),
          y.image.data_ptr<float>(),
          y.padded.data_ptr<float>(),
          y.mu.data_ptr<float>(),
          y.mu_sq.data_ptr<float>(),
          y.sigma.data_ptr<float>(),
          nullptr,
          out.data_ptr<float>(),
          ssim_weight};
}

// Output rows [begin, end) of all images (row r = image r / H, row r % H).
SCAT_ALWAYS_INLINE void ForwardRowsImpl(const Job& job, int64_t begin, int64_t end) {
  const Shape& s = job.s;
  const float ws = static_cast<float>(job.ssim_weight), wl = static_cast<float>(1 - job.ssim_weight);
  const float channels = static_cast<float>(s.c);
  RowStats st(s.w);
  std::vector<float> ssim_sum(static_cast<size_t>(s.w)), l1_sum(static_cast<size_t>(s.w));
  for (int64_t row = begin; row < end; ++row) {
    const int64_t n = row / s.h, i = row % s.h;
    std::fill(ssim_sum.begin(), ssim_sum.end(), 0.0f);
    std::fill(l1_sum.begin(), l1_sum.end(), 0.0f);
    for (int64_t c = 0; c < s.c; ++c) {
      const int64_t plane = n * s.c + c;
      const float* xpl = job.x + plane * s.plane();
      st.Compute(xpl, job.yp + plane * s.padded_plane(), s.h, s.w, i);
      const int64_t at = plane * s.plane() + i * s.w;
      const float* mu = st.mu(s.w);
      const float* exx = st.exx(s.w);
      const float* exy = st.exy(s.w);
      const float* ymu = job.ymu + at;
      const float* ymu_sq = job.ymu_sq + at;
      const float* ysig = job.ysig + at;
      const float* yrow = job.yi + at;
      const float* xrow = xpl + i * s.w;
      float* __restrict ss = ssim_sum.data();
      float* __restrict ls = l1_sum.data();
      for (int64_t j = 0; j < s.w; ++j) {
        const float mu_x = mu[j], mu_y = ymu[j];
        const float sigma_x = exx[j] - mu_x * mu_x;
        const float sigma_xy = exy[j] - mu_x * mu_y;
        const float num = (2.0f * mu_x * mu_y + kC1) * (2.0f * sigma_xy + kC2);
        const float den = (mu_x * mu_x + ymu_sq[j] + kC1) * (sigma_x + ysig[j] + kC2);
        float v = (1.0f - num / den) / 2.0f;
        v = v < 0.0f ? 0.0f : v;
        v = v > 1.0f ? 1.0f : v;
        ss[j] += v;
        ls[j] += std::fabs(yrow[j] - xrow[j]);
      }
    }
    float* orow = job.out + n * s.plane() + i * s.w;
    for (int64_t j = 0; j < s.w; ++j) orow[j] = ws * (ssim_sum[j] / channels) + wl * (l1_sum[j] / channels);
  }
}

// Planes [begin, end) (plane p = image p / C, channel p % C) of dL/dx.
SCAT_ALWAYS_INLINE void BackwardPlanesImpl(const Job& job, int64_t begin, int64_t end) {
  const Shape& s = job.s;
  const float gs_scale = static_cast<float>(job.ssim_weight / s.c);
  const float gl_scale = static_cast<float>((1 - job.ssim_weight) / s.c);
  const int64_t zw = s.w + 4, zplane = (s.h + 4) * zw;  // gradient maps zero-padded by 2
  RowStats st(s.w);
  std::vector<float> maps(static_cast<size_t>(3 * zplane));
  std::vector<float> xpad(static_cast<size_t>(s.padded_plane()));
  std::vector<float> col(static_cast<size_t>(3 * zw));
  for (int64_t plane = begin; plane < end; ++plane) {
    const int64_t n = plane / s.c;
    const float* xpl = job.x + plane * s.plane();
    const float* ypl = job.yp + plane * s.padded_plane();
    const float* gpl = job.grad + n * s.plane();
    float* dpl = job.out + plane * s.plane();
    std::fill(maps.begin(), maps.end(), 0.0f);
    float* ga = maps.data();
    float* gb = ga + zplane;
    float* gc = gb + zplane;
    // dL/d(window means) per output pixel: a for E[x], b for E[x²], c for E[xy].
    for (int64_t i = 0; i < s.h; ++i) {
      st.Compute(xpl, ypl, s.h, s.w, i);
      const float* mu = st.mu(s.w);
      const float* exx = st.exx(s.w);
      const float* exy = st.exy(s.w);
      const int64_t at = plane * s.plane() + i * s.w;
      const float* ymu = job.ymu + at;
      const float* ymu_sq = job.ymu_sq + at;
      const float* ysig = job.ysig + at;
      const float* grow = gpl + i * s.w;
      float* __restrict ra = ga + (i + 2) * zw + 2;
      float* __restrict rb = gb + (i + 2) * zw + 2;
      float* __restrict rc = gc + (i + 2) * zw + 2;
      WindowMeanGradients(mu, exx, exy, ymu, ymu_sq, ysig, grow, gs_scale, s.w, ra, rb, rc);
    }
    // Through the window means to the padded plane (each padded pixel is in up to nine
    // windows: sums over three rows, then three columns), then through the reflection padding.
    for (int64_t k = 0; k < s.h + 2; ++k) PaddedRow(xpl, s.h, s.w, k, xpad.data() + k * (s.w + 2));
    for (int64_t k = 0; k < s.h + 2; ++k) {
      const float* xr = xpad.data() + k * (s.w + 2);
      const float* yr = ypl + k * (s.w + 2);
      float* __restrict va = col.data();
      float* __restrict vb = va + zw;
      float* __restrict vc = vb + zw;
      const float* a0 = ga + k * zw;
      const float* b0 = gb + k * zw;
      const float* c0 = gc + k * zw;
      ColumnSums(a0, zw, va);
      ColumnSums(b0, zw, vb);
      ColumnSums(c0, zw, vc);
      float* drow = dpl + Reflect(k, s.h) * s.w;
      float* dpad = st.x(0, s.w);  // w + 2 scratch values
      for (int64_t l = 0; l < s.w + 2; ++l) {
        const float sa = va[l] + va[l + 1] + va[l + 2];
        const float sb = vb[l] + vb[l + 1] + vb[l + 2];
        const float sc = vc[l] + vc[l + 1] + vc[l + 2];
        dpad[l] = (sa + 2.0f * xr[l] * sb + yr[l] * sc) * (1.0f / 9.0f);
      }
      for (int64_t l = 0; l < s.w; ++l) drow[l] += dpad[l + 1];
      drow[1] += dpad[0];
      drow[s.w - 2] += dpad[s.w + 1];
    }
    // The L1 term: d|y − x|/dx = −sign(y − x) (0 where equal, as LibTorch's abs).
    const float* yipl = job.yi + plane * s.plane();
    for (int64_t p = 0; p < s.plane(); ++p) {
      const float d = yipl[p] - xpl[p];
      const float sign = d > 0 ? 1.0f : (d < 0 ? -1.0f : 0.0f);
      dpl[p] -= sign * gpl[p] * gl_scale;
    }
  }
}

SCAT_AVX2 void ForwardRowsAvx2(const Job& job, int64_t b, int64_t e) { ForwardRowsImpl(job, b, e); }
SCAT_AVX2 void BackwardPlanesAvx2(const Job& job, int64_t b, int64_t e) { BackwardPlanesImpl(job, b, e); }

void ForwardRows(const Job& job, int64_t b, int64_t e) {
  if (CpuHasAvx2()) return ForwardRowsAvx2(job, b, e);
  ForwardRowsImpl(job, b, e);
}

void BackwardPlanes(const Job& job, int64_t b, int64_t e) {
  if (CpuHasAvx2()) return BackwardPlanesAvx2(job, b, e);
  BackwardPlanesImpl(job, b, e);
}

}  // namespace

bool Applies(const torch::Tensor& x, const TargetPlanes& y) {
  // The backward gives dL/dx only: a target that needs a gradient takes the tensor form.
  auto ok = [&](const torch::Tensor& t) {
    return t.defined() && t.device().is_cpu() && t.scalar_type() == torch::kFloat && t.is_contiguous() && t.dim() == 4;
  };
  for (const auto* t : {&y.image, &y.padded, &y.mu, &y.mu_sq, &y.sigma})
    if (t->defined() && t->requires_grad()) return false;
  if (!ok(x) || !ok(y.image) || !ok(y.padded) || !ok(y.mu) || !ok(y.mu_sq) || !ok(y.sigma)) return false;
  if (x.sizes() != y.image.sizes() || y.mu.sizes() != x.sizes() || y.mu_sq.sizes() != x.sizes() ||
      y.sigma.sizes() != x.sizes())
    return false;
  if (y.padded.size(0) != x.size(0) || y.padded.size(1) != x.size(1) || y.padded.size(2) != x.size(2) + 2 ||
      y.padded.size(3) != x.size(3) + 2)
    return false;
  return x.size(2) >= 2 && x.size(3) >= 2 && x.size(1) >= 1;
}

torch::Tensor Forward(const torch::Tensor& x, const TargetPlanes& y, double ssim_weight) {
  auto out = torch::empty({x.size(0), 1, x.size(2), x.size(3)}, x.options());
  const Job job = MakeJob(x, y, ssim_weight, out);
  at::parallel_for(0, job.s.n * job.s.h, 8, [&](int64_t b, int64_t e) { ForwardRows(job, b, e); });
  return out;
}

torch::Tensor Backward(const torch::Tensor& x, const TargetPlanes& y, double ssim_weight, const torch::Tensor& grad) {
  auto dx = torch::zeros_like(x);
  auto grad_c = grad.contiguous();
  Job job = MakeJob(x, y, ssim_weight, dx);
  job.grad = grad_c.data_ptr<float>();
  at::parallel_for(0, job.s.n * job.s.c, 1, [&](int64_t b, int64_t e) { BackwardPlanes(job, b, e); });
  return dx;
}

}  // namespace scat::loss::kernel
