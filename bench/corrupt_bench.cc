// bench-corrupt: time per KITTI-C corruption and severity on one 640x192 frame, and the total
// for all 90 cases on 1 and 2 threads (the target: < 0.5 s on 2 cores; the original Python
// takes about 10 s). Uses ../shared/data/kittic_reference/clean.png when present (or
// $SCAT_SHARED_DIR), else a synthetic frame. Official frost textures from ../shared/data/frost
// when present, else the procedural ones.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include <atomic>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "core/corrupt/corruption.h"
#include "core/io/image.h"
#include "core/util/allocator.h"

using namespace scat;

namespace {

std::string Shared() {
  const char* e = std::getenv("SCAT_SHARED_DIR");
  return e ? e : "../shared";
}

const cv::Mat& Frame() {
  static const cv::Mat kFrame = [] {
    auto m = ReadImage(Shared() + "/data/kittic_reference/clean.png");
    cv::Mat rgb;
    if (m.ok()) {
      cv::cvtColor(*m, rgb, cv::COLOR_BGR2RGB);
      return rgb;
    }
    rgb.create(192, 640, CV_8UC3);
    for (int y = 0; y < 192; ++y)
      for (int x = 0; x < 640; ++x)
        rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(x * 255 / 640), uint8_t(y * 255 / 192),
                                            uint8_t(127 + 120 * std::sin(x * 0.05)));
    return rgb;
  }();
  return kFrame;
}

const corrupt::CorruptOptions& Options() {
  static const corrupt::CorruptOptions kOpts = [] {
    corrupt::CorruptOptions o;
    auto t = corrupt::FrostTextures::Load(Shared() + "/data/frost");
    o.frost_textures = t.ok() ? *t : corrupt::FrostTextures::Procedural();
    return o;
  }();
  return kOpts;
}

void BM_Case(benchmark::State& state, std::string name, int severity) {
  for (auto _ : state) {
    auto r = corrupt::Corrupt(Frame(), name, severity, Options());
    if (!r.ok()) state.SkipWithError(r.status().ToString().c_str());
    benchmark::DoNotOptimize(r);
  }
}

void BM_All90(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  std::vector<std::pair<std::string, int>> cases;
  for (const auto& c : corrupt::ListCorruptions())
    for (int s = 1; s <= 5; ++s) cases.emplace_back(c.name, s);
  // Process CPU seconds per pass: on a shared machine wall time includes waiting for the cores;
  // cpu_s / threads is what the pass would take on `threads` idle cores.
  auto cpu_now = [] {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  };
  double cpu = 0;
  for (auto _ : state) {
    const double c0 = cpu_now();
    std::atomic<size_t> next{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&] {
        for (size_t i; (i = next++) < cases.size();) {
          auto r = corrupt::Corrupt(Frame(), cases[i].first, cases[i].second, Options());
          benchmark::DoNotOptimize(r);
        }
      });
    for (auto& t : pool) t.join();
    cpu += cpu_now() - c0;
  }
  state.counters["cpu_s"] = cpu / state.iterations();
  state.SetLabel(std::to_string(cases.size()) + " cases");
}

}  // namespace

int main(int argc, char** argv) {
  std::printf("%s\n", scat::ConfigureAllocator().c_str());
  for (const auto& c : corrupt::ListCorruptions())
    for (int s = 1; s <= 5; ++s)
      benchmark::RegisterBenchmark(("BM_Case/" + c.name + "/" + std::to_string(s)).c_str(), BM_Case, c.name, s)
          ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_All90", BM_All90)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
