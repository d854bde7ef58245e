#include "core/geometry/warp.h"

#include <ATen/Parallel.h>
#include <torch/autograd.h>
#include <torch/nn/functional.h>

#include <algorithm>

namespace scat {
namespace F = torch::nn::functional;

namespace {
torch::Tensor Batched(const torch::Tensor& m, int64_t B) { return m.dim() == 2 ? m.unsqueeze(0).expand({B, 4, 4}) : m; }

constexpr float kEps = 1e-7f;  // as LibTorch applies the double 1e-7 to a float tensor

// f(b, begin, end) over runs of pixels [begin, end) of each image b < B of n pixels, in parallel.
template <typename Fn>
void ForEachRun(int64_t B, int64_t n, const Fn& f) {
  constexpr int64_t kRun = 8192;
  const int64_t runs = (n + kRun - 1) / kRun;
  at::parallel_for(0, B * runs, 1, [&](int64_t begin, int64_t end) {
    for (int64_t r = begin; r < end; ++r) {
      const int64_t b = r / runs, i0 = (r % runs) * kRun;
      f(b, i0, std::min(n, i0 + kRun));
    }
  });
}

// Σ x[i] y[i] in double, eight partial sums (vectorisable, and exact to far below float).
double Dot(const float* x, const float* y, int64_t n) {
  double part[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int64_t i = 0;
  for (; i + 8 <= n; i += 8)
    for (int k = 0; k < 8; ++k) part[k] += static_cast<double>(x[i + k]) * static_cast<double>(y[i + k]);
  double sum = 0;
  for (; i < n; ++i) sum += static_cast<double>(x[i]) * static_cast<double>(y[i]);
  for (double v : part) sum += v;
  return sum;
}

// grid = (xy / (z + 1e-7) / (size − 1) − 0.5) · 2 from cam = P · points, on the CPU in one pass
// each way. The forward runs the same float operations as the whole-tensor form (matmul, then
// divide, subtract, multiply), so the grid has the same bits; the backward gives dL/dP (sums
// over the pixels in double) and dL/dpoints without the batched matmuls of autograd's form,
// whose (3 x HW) · (HW x 4) reduction is slow in BLAS.
class ProjectToGrid : public torch::autograd::Function<ProjectToGrid> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& P, const torch::Tensor& points,
                               int64_t height, int64_t width) {
    auto cam = torch::matmul(P, points).contiguous();  // (B, 3, HW)
    const int64_t B = points.size(0), n = height * width;
    auto grid = torch::empty({B, height, width, 2}, points.options());
    const float* c = cam.data_ptr<float>();
    float* g = grid.data_ptr<float>();
    const float ex = static_cast<float>(width - 1), ey = static_cast<float>(height - 1);
    ForEachRun(B, n, [&](int64_t b, int64_t begin, int64_t end) {
      const float* cx = c + b * 3 * n;
      const float* cy = cx + n;
      const float* cz = cy + n;
      float* gb = g + b * 2 * n;
      for (int64_t i = begin; i < end; ++i) {
        const float z = cz[i] + kEps;
        gb[2 * i] = (cx[i] / z / ex - 0.5f) * 2.0f;
        gb[2 * i + 1] = (cy[i] / z / ey - 0.5f) * 2.0f;
      }
    });
    ctx->save_for_backward({P, points, cam});
    ctx->saved_data["height"] = height;
    ctx->saved_data["width"] = width;
    return grid;
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx, torch::autograd::tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    auto P = saved[0].contiguous(), points = saved[1].contiguous();
    const auto& cam = saved[2];
    const int64_t height = ctx->saved_data["height"].toInt(), width = ctx->saved_data["width"].toInt();
    const int64_t B = points.size(0), n = height * width;
    auto gg = grads[0].contiguous();
    auto grad_cam = torch::empty({B, 3, n}, points.options());
    const float* c = cam.data_ptr<float>();
    const float* g = gg.data_ptr<float>();
    float* gc = grad_cam.data_ptr<float>();
    const float sx = 2.0f / static_cast<float>(width - 1), sy = 2.0f / static_cast<float>(height - 1);
    ForEachRun(B, n, [&](int64_t b, int64_t begin, int64_t end) {
      const float* cx = c + b * 3 * n;
      const float* cy = cx + n;
      const float* cz = cy + n;
      const float* gg_b = g + b * 2 * n;
      float* gx_out = gc + b * 3 * n;
      float* gy_out = gx_out + n;
      float* gz_out = gy_out + n;
      for (int64_t i = begin; i < end; ++i) {
        const float inv_z = 1.0f / (cz[i] + kEps);
        const float gx = gg_b[2 * i] * sx * inv_z, gy = gg_b[2 * i + 1] * sy * inv_z;
        gx_out[i] = gx;
        gy_out[i] = gy;
        gz_out[i] = -(gx * cx[i] + gy * cy[i]) * inv_z;
      }
    });
    torch::Tensor grad_P, grad_points;
    if (ctx->needs_input_grad(0)) {
      // dL/dP[b, r, j] = Σ_i grad_cam[b, r, i] · points[b, j, i]
      auto acc = torch::zeros({B, 3, 4}, points.options().dtype(torch::kDouble));
      const float* pt = points.data_ptr<float>();
      double* a = acc.data_ptr<double>();
      at::parallel_for(0, B * 12, 1, [&](int64_t begin, int64_t end) {
        for (int64_t t = begin; t < end; ++t) {
          const int64_t b = t / 12, r = (t % 12) / 4, j = t % 4;
          const float* x = gc + (b * 3 + r) * n;
          const float* y = pt + (b * 4 + j) * n;
          a[t] = Dot(x, y, n);
        }
      });
      grad_P = acc.to(P.scalar_type());
    }
    if (ctx->needs_input_grad(1)) {
      // dL/dpoints[b, j, i] = Σ_r P[b, r, j] · grad_cam[b, r, i]
      grad_points = torch::empty_like(points);
      const float* p = P.data_ptr<float>();
      float* gp = grad_points.data_ptr<float>();
      at::parallel_for(0, B * 4, 1, [&](int64_t begin, int64_t end) {
        for (int64_t t = begin; t < end; ++t) {
          const int64_t b = t / 4, j = t % 4;
          const float p0 = p[b * 12 + j], p1 = p[b * 12 + 4 + j], p2 = p[b * 12 + 8 + j];
          const float* g0 = gc + b * 3 * n;
          float* out = gp + t * n;
          for (int64_t i = 0; i < n; ++i) out[i] = p0 * g0[i] + p1 * g0[n + i] + p2 * g0[2 * n + i];
        }
      });
    }
    return {grad_P, grad_points, torch::Tensor(), torch::Tensor()};
  }
};

// P = (K · T)[:, :3] (B, 3, 4).
torch::Tensor ProjectionMatrix(const torch::Tensor& points, const torch::Tensor& K, const torch::Tensor& T) {
  return torch::matmul(Batched(K.to(points.options()), points.size(0)), T).slice(1, 0, 3);
}

// The whole-tensor form: cam = P · points, pix = xy / (z + 1e-7), normalised to [−1, 1].
torch::Tensor GridFromProjection(const torch::Tensor& P, const torch::Tensor& points, int height, int width) {
  const int64_t B = points.size(0);
  auto cam = torch::matmul(P, points);  // (B, 3, HW)
  auto pix = cam.slice(1, 0, 2) / (cam.slice(1, 2, 3) + 1e-7);
  pix = pix.view({B, 2, height, width}).permute({0, 2, 3, 1});
  // Divide (not multiply by the reciprocal), as the reference does: the grid is what the
  // photometric error is most sensitive to.
  auto extent = torch::tensor({static_cast<double>(width - 1), static_cast<double>(height - 1)}, points.options());
  return (pix / extent - 0.5) * 2;
}

bool FusedProjectionApplies(const torch::Tensor& P, const torch::Tensor& points) {
  return points.device().is_cpu() && points.scalar_type() == torch::kFloat && P.scalar_type() == torch::kFloat &&
         P.device().is_cpu() && points.dim() == 3 && points.size(1) == 4 && P.dim() == 3;
}
}  // namespace

torch::Tensor CameraRays(const torch::Tensor& inv_K, int64_t B, int64_t H, int64_t W, const torch::TensorOptions& opts) {
  auto ys = torch::arange(H, opts).view({H, 1}).expand({H, W});
  auto xs = torch::arange(W, opts).view({1, W}).expand({H, W});
  auto pix = torch::stack({xs.reshape(-1), ys.reshape(-1), torch::ones({H * W}, opts)}, 0);  // (3, HW)
  auto Kinv = Batched(inv_K.to(opts), B).slice(1, 0, 3).slice(2, 0, 3);
  return torch::matmul(Kinv, pix.unsqueeze(0).expand({B, 3, H * W}));
}

torch::Tensor BackprojectRays(const torch::Tensor& depth, const torch::Tensor& rays) {
  const int64_t B = depth.size(0), HW = depth.size(2) * depth.size(3);
  auto cam = depth.reshape({B, 1, HW}) * rays;
  return torch::cat({cam, torch::ones({B, 1, HW}, depth.options())}, 1);
}

torch::Tensor BackprojectDepth(const torch::Tensor& depth, const torch::Tensor& inv_K) {
  return BackprojectRays(depth, CameraRays(inv_K, depth.size(0), depth.size(2), depth.size(3), depth.options()));
}

torch::Tensor Project3D(const torch::Tensor& points, const torch::Tensor& K, const torch::Tensor& T,
                        int height, int width) {
  auto P = ProjectionMatrix(points, K, T);
  if (FusedProjectionApplies(P, points)) return ProjectToGrid::apply(P, points, height, width);
  return GridFromProjection(P, points, height, width);
}

torch::Tensor Project3DTensors(const torch::Tensor& points, const torch::Tensor& K, const torch::Tensor& T,
                               int height, int width) {
  return GridFromProjection(ProjectionMatrix(points, K, T), points, height, width);
}

torch::Tensor SampleWithGrid(const torch::Tensor& source, const torch::Tensor& grid) {
  return F::grid_sample(source, grid,
                        F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kBorder).align_corners(true));
}

torch::Tensor WarpImage(const torch::Tensor& source, const torch::Tensor& depth, const torch::Tensor& T,
                        const torch::Tensor& K, const torch::Tensor& inv_K) {
  auto points = BackprojectDepth(depth, inv_K);
  auto grid = Project3D(points, K, T, static_cast<int>(depth.size(2)), static_cast<int>(depth.size(3)));
  return SampleWithGrid(source, grid);
}

}  // namespace scat
