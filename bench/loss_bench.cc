// bench-loss: the Monodepth2 loss of one training step (4 scales, 2 sources, automask), forward
// and backward, on random frames and disparities at each training size (R18 batch 4 shapes),
// and the photometric error alone (one warped source against the target), forward and
// backward, and back-projection + projection to the sampling grid, forward and backward. Prints
// milliseconds per call, and for the fused CPU kernels their time as a share of the
// whole-tensor forms (x_tensors, same run) (after one untimed call: first touches of fresh memory cost ~13 µs per
// 4 KiB page on this VM and would dominate the first calls).
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "bench/bench_clock.h"
#include "core/geometry/warp.h"
#include "core/loss/monodepth_loss.h"
#include "core/loss/photometric.h"
#include "core/util/allocator.h"
#include "core/util/threads.h"

using namespace scat;
using scat::bench::Clock;
using scat::bench::Seconds;

namespace {

double MsPerCall(int iters, const std::function<void()>& f) {
  f();
  const auto t0 = Clock::now();
  for (int i = 0; i < iters; ++i) f();
  return 1e3 * Seconds(t0) / iters;
}

loss::LossInputs RandomInputs(int batch, int height, int width) {
  loss::LossInputs in;
  in.target = torch::rand({batch, 3, height, width});
  for (int s = 0; s < 4; ++s) {
    in.target_pyramid.push_back(s == 0 ? in.target : torch::rand({batch, 3, height >> s, width >> s}));
    in.disparities.push_back(torch::rand({batch, 1, height >> s, width >> s}).mul_(0.5).add_(0.1).requires_grad_());
  }
  auto K = torch::tensor({{0.58f * width, 0.f, 0.5f * width, 0.f},
                          {0.f, 1.92f * height, 0.5f * height, 0.f},
                          {0.f, 0.f, 1.f, 0.f},
                          {0.f, 0.f, 0.f, 1.f}});
  in.K = K.expand({batch, 4, 4}).contiguous();
  in.inv_K = torch::inverse(K).expand({batch, 4, 4}).contiguous();
  for (int i = 0; i < 2; ++i) {
    in.sources.push_back(torch::rand({batch, 3, height, width}));
    auto T = torch::eye(4).expand({batch, 4, 4}).clone();
    T.select(2, 3).slice(1, 2, 3).fill_(i == 0 ? 0.1 : -0.1);
    in.transforms.push_back(T.requires_grad_());
  }
  return in;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string policy = ConfigureAllocator();
  CLI::App app{"bench-loss: Monodepth2 loss forward + backward per training size"};
  std::vector<std::string> sizes{"320x96", "640x192"};
  int batch = 4, iters = 5, threads = 0;
  std::string profile;
  app.add_option("--sizes", sizes, "training sizes WxH");
  app.add_option("--batch", batch, "batch size");
  app.add_option("--iters", iters, "timed calls per case (after one untimed)");
  app.add_option("--threads", threads, "intra-op threads (0 = every core)");
  app.add_option("--profile", profile,
                 "after the timed calls, write a chrome://tracing JSON of one loss forward + backward to PREFIX.<size>.json");
  CLI11_PARSE(app, argc, argv);
  ConfigureTorchThreads(threads);
  std::printf("%s\nthreads %d, batch %d, %d calls per case\n", policy.c_str(), torch::get_num_threads(), batch, iters);
  std::printf("%-8s %11s %11s %11s %11s %12s %11s %11s\n", "size", "loss_fwd", "loss_fb", "photo_fwd", "photo_fb",
              "x_tensors", "warp_fb", "x_tensors");
  torch::manual_seed(0);
  for (const auto& size : sizes) {
    const int w = std::stoi(size.substr(0, size.find('x'))), h = std::stoi(size.substr(size.find('x') + 1));
    auto in = RandomInputs(batch, h, w);
    loss::MonodepthLossOptions opt;
    const double loss_fwd = MsPerCall(iters, [&] {
      torch::NoGradGuard no_grad;
      loss::MonodepthLoss(in, opt);
    });
    const double loss_fb = MsPerCall(iters, [&] { loss::MonodepthLoss(in, opt).total.backward(); });
    if (!profile.empty()) {
      torch::autograd::profiler::RecordProfile p(profile + "." + size + ".json");
      loss::MonodepthLoss(in, opt).total.backward();
    }
    auto pred = in.sources[0].clone().requires_grad_();
    const loss::PhotometricTarget target(in.target);
    const double photo_fwd = MsPerCall(iters, [&] {
      torch::NoGradGuard no_grad;
      loss::PhotometricError(pred, target);
    });
    const double photo_fb = MsPerCall(iters, [&] { loss::PhotometricError(pred, target).mean().backward(); });
    const double photo_tensors_fb =
        MsPerCall(iters, [&] { loss::PhotometricErrorTensors(pred, target).mean().backward(); });
    auto depth = torch::rand({batch, 1, h, w}).mul_(10).add_(1).requires_grad_();
    auto warp = [&](bool fused) {
      auto points = BackprojectDepth(depth, in.inv_K);
      auto grid = fused ? Project3D(points, in.K, in.transforms[0], h, w)
                        : Project3DTensors(points, in.K, in.transforms[0], h, w);
      grid.sum().backward();
    };
    const double warp_fb = MsPerCall(iters, [&] { warp(true); });
    const double warp_tensors_fb = MsPerCall(iters, [&] { warp(false); });
    std::printf("%-8s %11.1f %11.1f %11.1f %11.1f %12.2f %11.1f %11.2f\n", size.c_str(), loss_fwd, loss_fb, photo_fwd,
                photo_fb, photo_fb / photo_tensors_fb, warp_fb, warp_fb / warp_tensors_fb);
    std::fflush(stdout);
  }
  return 0;
}
