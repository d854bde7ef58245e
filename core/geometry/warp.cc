#include "core/geometry/warp.h"

#include <torch/nn/functional.h>

namespace scat {
namespace F = torch::nn::functional;

namespace {
torch::Tensor Batched(const torch::Tensor& m, int64_t B) { return m.dim() == 2 ? m.unsqueeze(0).expand({B, 4, 4}) : m; }
}  // namespace

torch::Tensor BackprojectDepth(const torch::Tensor& depth, const torch::Tensor& inv_K) {
  const int64_t B = depth.size(0), H = depth.size(2), W = depth.size(3);
  auto opts = depth.options();
  auto ys = torch::arange(H, opts).view({H, 1}).expand({H, W});
  auto xs = torch::arange(W, opts).view({1, W}).expand({H, W});
  auto pix = torch::stack({xs.reshape(-1), ys.reshape(-1), torch::ones({H * W}, opts)}, 0);  // (3, HW)
  auto Kinv = Batched(inv_K.to(opts), B).slice(1, 0, 3).slice(2, 0, 3);
  auto cam = torch::matmul(Kinv, pix.unsqueeze(0).expand({B, 3, H * W}));
  cam = depth.reshape({B, 1, H * W}) * cam;
  return torch::cat({cam, torch::ones({B, 1, H * W}, opts)}, 1);
}

torch::Tensor Project3D(const torch::Tensor& points, const torch::Tensor& K, const torch::Tensor& T,
                        int height, int width) {
  const int64_t B = points.size(0);
  auto P = torch::matmul(Batched(K.to(points.options()), B), T).slice(1, 0, 3);
  auto cam = torch::matmul(P, points);  // (B, 3, HW)
  auto pix = cam.slice(1, 0, 2) / (cam.slice(1, 2, 3) + 1e-7);
  pix = pix.view({B, 2, height, width}).permute({0, 2, 3, 1});
  // Divide (not multiply by the reciprocal), as the reference does: the grid is what the
  // photometric error is most sensitive to.
  auto extent = torch::tensor({static_cast<double>(width - 1), static_cast<double>(height - 1)}, points.options());
  return (pix / extent - 0.5) * 2;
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
