// bench-depth-forward: DepthNet-R18 forward at 640x192 (batch 1 and 4), plain eager module vs
// the InferenceDepthNet fast path, against the machine's convolution peak measured in the
// same run. Prints latency, GFLOP/s (16.0 GFLOP per frame at R18 640x192, REFERENCE §2,
// direct-convolution FLOPs), % of peak, the fast/plain ratio and the output difference.
//
//   build/bin/bench-depth-forward [--threads 2] [--iters 10] [--batches 1,4]
#include <CLI/CLI.hpp>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <functional>

#include "core/model/depth_net.h"
#include "core/model/inference_depth_net.h"
#include "core/model/precision.h"
#include "core/util/allocator.h"

using namespace scat;

namespace {
constexpr double kGflopPerFrame = 16.0;

bool g_cpu_time = false;

double NowMs() {
  if (g_cpu_time) {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
  }
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Median time in ms (wall, or process CPU with --cpu-time) of `iters` calls after two
// warm-up calls.
double MedianMs(int iters, const std::function<void()>& fn) {
  for (int i = 0; i < 2; ++i) fn();
  std::vector<double> t;
  for (int i = 0; i < iters; ++i) {
    double a = NowMs();
    fn();
    t.push_back(NowMs() - a);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// The best GFLOP/s of a few large 3x3 convolutions through LibTorch (fp32, channels-last and
// NCHW), counting direct-convolution FLOPs (oneDNN may use Winograd, which can exceed it).
double ConvPeakGflops(int iters) {
  struct Shape { int64_t c, h, w, n; };
  double best = 0;
  for (const Shape& s : {Shape{256, 48, 160, 1}, Shape{128, 96, 320, 1}, Shape{512, 24, 80, 4}}) {
    for (bool nhwc : {true, false}) {
      auto fmt = nhwc ? c10::MemoryFormat::ChannelsLast : c10::MemoryFormat::Contiguous;
      auto x = torch::rand({s.n, s.c, s.h, s.w}).contiguous(fmt);
      auto w = torch::rand({s.c, s.c, 3, 3}).contiguous(fmt);
      double ms = MedianMs(iters, [&] { torch::conv2d(x, w, {}, 1, 1); });
      double gflop = 2.0 * s.c * s.c * 9 * s.h * s.w * s.n / 1e9;
      std::printf("  conv3x3 %ld->%ld at %ldx%ld x%ld %s: %7.2f ms  %6.1f GFLOP/s\n", s.c, s.c, s.w, s.h, s.n,
                  nhwc ? "NHWC" : "NCHW", ms, gflop / ms * 1e3);
      best = std::max(best, gflop / ms * 1e3);
    }
  }
  return best;
}
}  // namespace

int main(int argc, char** argv) {
  std::printf("%s\n", scat::ConfigureAllocator().c_str());
  CLI::App app{"bench-depth-forward: DepthNet-R18 640x192 forward, plain vs fast path"};
  int threads = 2, iters = 10;
  std::vector<int> batches = {1, 4};
  app.add_option("--threads", threads, "intra-op threads")->capture_default_str();
  app.add_option("--iters", iters, "timed iterations per measurement (median reported)")->capture_default_str();
  app.add_option("--batches", batches, "batch sizes")->delimiter(',');
  app.add_flag("--cpu-time", g_cpu_time,
               "report process CPU time instead of wall time (stable on a busy machine with --threads 1)");
  CLI11_PARSE(app, argc, argv);
  torch::set_num_threads(threads);
  c10::InferenceMode guard;

  std::printf("threads %d, iters %d (median of %s)\nmachine convolution peak:\n", threads, iters,
              g_cpu_time ? "process CPU time" : "wall time");
  const double peak = ConvPeakGflops(iters);
  std::printf("  peak: %.1f GFLOP/s\n\n", peak);

  torch::manual_seed(0);
  Architecture arch;  // R18, 640x192, κ = 1
  DepthNet net(arch);
  net->eval();
  InferenceDepthNet fast(net);

  std::printf("%-6s %12s %12s %10s %10s %8s %12s\n", "batch", "plain ms/fr", "fast ms/fr", "fast GF/s",
              "% of peak", "ratio", "max rel err");
  for (int b : batches) {
    auto x = torch::rand({b, 3, arch.height, arch.width});
    auto ref = net->forward(x)[0];
    auto got = fast.forward(x)[0];
    double err = (got - ref).abs().max().item<double>() / ref.abs().max().item<double>();
    double plain = MedianMs(std::max(3, iters / 2), [&] { net->forward(x); }) / b;
    double opt = MedianMs(iters, [&] { fast.forward(x); }) / b;
    double gf = kGflopPerFrame / opt * 1e3;
    std::printf("%-6d %12.1f %12.1f %10.1f %9.0f%% %8.3f %12.2e\n", b, plain, opt, gf, 100 * gf / peak, opt / plain,
                err);
  }
  std::printf("\ntargets: ratio <= 0.35, >= 50%% of peak, max rel err <= 1e-4\n");
  // bfloat16 (where the CPU has it natively): the fast path in bf16 against the fp32 fast
  // path, both timed here; the error is the disparity's and the depth's (1/disp) against fp32.
  if (!CpuHasNativeBf16()) {
    std::printf("\nbf16: this CPU has no native bfloat16 (avx512_bf16 / amx_bf16): skipped\n");
    return 0;
  }
  InferenceDepthNet bf16(net, false, Precision::kBFloat16);
  std::printf("\n%-6s %12s %12s %10s %12s %14s\n", "batch", "fp32 ms/fr", "bf16 ms/fr", "bf16/fp32", "max disp err",
              "mean depth err");
  for (int b : batches) {
    auto x = torch::rand({b, 3, arch.height, arch.width});
    auto ref = fast.forward(x)[0];
    auto got = bf16.forward(x)[0];
    const double disp_err = (got - ref).abs().max().item<double>();
    const double depth_err = ((1.0 / got - 1.0 / ref).abs() * ref).mean().item<double>();  // |Δ(1/d)| / (1/d)
    double f32 = 0, b16 = 0;
    for (int round = 0; round < 2; ++round) {  // alternated, the second round reported
      f32 = MedianMs(iters, [&] { fast.forward(x); }) / b;
      b16 = MedianMs(iters, [&] { bf16.forward(x); }) / b;
    }
    std::printf("%-6d %12.1f %12.1f %10.3f %12.2e %14.2e\n", b, f32, b16, b16 / f32, disp_err, depth_err);
  }
  std::printf("target (issue 21): bf16 <= 0.25x the PyTorch twin's fp32 time (bench/compare_pytorch.sh)\n");
  return 0;
}
