#include "core/model/max_pool.h"

#include <ATen/Parallel.h>
#include <torch/autograd.h>
#include <torch/torch.h>

#include <limits>
#include <vector>

#include "core/util/cpu_dispatch.h"

namespace scat {
namespace {

struct Pool {
  int64_t planes, h, w, oh, ow;
};

// Input row r (0 ≤ r < h) as w + 2 values with −inf at both ends (rows outside the image are
// skipped by the caller: they hold no candidate).
SCAT_ALWAYS_INLINE void PaddedRow(const float* plane, const Pool& p, int64_t r, float* out) {
  constexpr float kLow = -std::numeric_limits<float>::infinity();
  out[0] = kLow;
  out[p.w + 1] = kLow;
  const float* src = plane + r * p.w;
  for (int64_t c = 0; c < p.w; ++c) out[c + 1] = src[c];
}

// Planes [begin, end): values and plane-local argmax indices, LibTorch's rule: the window in
// row-major order, a value replaces the running maximum if greater or NaN.
SCAT_ALWAYS_INLINE void ForwardImpl(const float* x, float* y, int32_t* idx, const Pool& p, int64_t begin, int64_t end) {
  // Output column j reads padded columns 2j..2j+2 ≤ 2·ow ≤ w + 1.
  std::vector<float> rows(static_cast<size_t>(3 * (p.w + 2)));
  for (int64_t pl = begin; pl < end; ++pl) {
    const float* xp = x + pl * p.h * p.w;
    for (int64_t i = 0; i < p.oh; ++i) {
      float* m = y + (pl * p.oh + i) * p.ow;
      int32_t* id = idx + (pl * p.oh + i) * p.ow;
      const int64_t r0 = 2 * i - 1;
      const int64_t first_row = r0 < 0 ? 0 : r0;
      for (int64_t j = 0; j < p.ow; ++j) {
        m[j] = -std::numeric_limits<float>::infinity();
        id[j] = static_cast<int32_t>(first_row * p.w + (j == 0 ? 0 : 2 * j - 1));
      }
      for (int u = 0; u < 3; ++u) {
        const int64_t r = r0 + u;
        if (r < 0 || r >= p.h) continue;
        float* row = rows.data() + u * (p.w + 2);
        PaddedRow(xp, p, r, row);
        for (int v = 0; v < 3; ++v) {
          const int32_t base = static_cast<int32_t>(r * p.w - 1 + v);
          for (int64_t j = 0; j < p.ow; ++j) {
            const float val = row[2 * j + v];
            const float old = m[j];
            const bool greater = val > old;
            const bool nan = val != val;
            const int32_t at = base + static_cast<int32_t>(2 * j);
            float nm = greater ? val : old;
            int32_t ni = greater ? at : id[j];
            nm = nan ? val : nm;
            ni = nan ? at : ni;
            m[j] = nm;
            id[j] = ni;
          }
        }
      }
    }
  }
}

SCAT_AVX2 void ForwardAvx2(const float* x, float* y, int32_t* idx, const Pool& p, int64_t b, int64_t e) {
  ForwardImpl(x, y, idx, p, b, e);
}

void Forward(const float* x, float* y, int32_t* idx, const Pool& p, int64_t b, int64_t e) {
  if (CpuHasAvx2()) return ForwardAvx2(x, y, idx, p, b, e);
  ForwardImpl(x, y, idx, p, b, e);
}

class MaxPoolFn : public torch::autograd::Function<MaxPoolFn> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x) {
    const int64_t h = x.size(2), w = x.size(3);
    const Pool p{x.size(0) * x.size(1), h, w, (h - 1) / 2 + 1, (w - 1) / 2 + 1};
    auto y = torch::empty({x.size(0), x.size(1), p.oh, p.ow}, x.options());
    auto idx = torch::empty({x.size(0), x.size(1), p.oh, p.ow}, x.options().dtype(torch::kInt));
    const float* xp = x.data_ptr<float>();
    float* yp = y.data_ptr<float>();
    int32_t* ip = idx.data_ptr<int32_t>();
    at::parallel_for(0, p.planes, 1, [&](int64_t b, int64_t e) { Forward(xp, yp, ip, p, b, e); });
    ctx->save_for_backward({idx});
    ctx->saved_data["h"] = h;
    ctx->saved_data["w"] = w;
    ctx->mark_non_differentiable({idx});
    return y;
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx, torch::autograd::tensor_list grads) {
    const auto idx = ctx->get_saved_variables()[0];
    const int64_t h = ctx->saved_data["h"].toInt(), w = ctx->saved_data["w"].toInt();
    auto g = grads[0].contiguous();
    auto dx = torch::zeros({idx.size(0), idx.size(1), h, w}, g.options());
    const int64_t planes = idx.size(0) * idx.size(1), outs = idx.size(2) * idx.size(3);
    const int32_t* ip = idx.data_ptr<int32_t>();
    const float* gp = g.data_ptr<float>();
    float* dp = dx.data_ptr<float>();
    at::parallel_for(0, planes, 1, [&](int64_t b, int64_t e) {
      for (int64_t pl = b; pl < e; ++pl) {
        float* d = dp + pl * h * w;
        const int32_t* id = ip + pl * outs;
        const float* gr = gp + pl * outs;
        for (int64_t k = 0; k < outs; ++k) d[id[k]] += gr[k];
      }
    });
    return {dx};
  }
};

}  // namespace

torch::Tensor MaxPool3x3Stride2(const torch::Tensor& x) {
  const bool fused = x.device().is_cpu() && x.scalar_type() == torch::kFloat && x.dim() == 4 && x.is_contiguous() &&
                     x.size(2) >= 1 && x.size(3) >= 1 && x.size(2) * x.size(3) < (int64_t{1} << 31);
  if (!fused) return torch::max_pool2d(x, 3, 2, 1);
  return MaxPoolFn::apply(x);
}

}  // namespace scat
