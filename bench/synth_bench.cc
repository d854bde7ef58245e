// bench-synth: TinyCity rendering speed.
//
//   bench-synth [--width 640] [--height 192] [--frames 100] [--threads 0] [--seed 1]
//
// Prints frames/s of (a) rendering alone (Renderer::RenderInto, reusing the frame's
// buffers as scat-synth's workers do), one frame at a time on `threads` workers (the
// issue's ≥100 frames/s target at 640x192), (b) the same on one thread (the baseline, same
// run), and (c) render + PNG encode of image and depth, frames spread over the workers as
// scat-synth does (no disk writes), for the left camera alone and for the stereo pair
// (image_02 + image_03, scat-synth's default). The machine is shared, so numbers are
// noisy; the CPU-ms/frame figures do not count time other jobs hold the cores.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <sys/resource.h>

#include <thread>

#include "bench/bench_clock.h"
#include "core/io/depth_png.h"
#include "core/io/image.h"
#include "core/synth/renderer.h"
#include "core/util/allocator.h"

using namespace scat;
using scat::bench::Clock;
using scat::bench::CpuSeconds;
using scat::bench::Seconds;

int main(int argc, char** argv) {
  std::printf("%s\n", scat::ConfigureAllocator().c_str());
  CLI::App app{"bench-synth: TinyCity rendering speed"};
  synth::SceneOptions so;
  int threads = 0;
  uint64_t seed = 1;
  app.add_option("--width", so.width)->capture_default_str();
  app.add_option("--height", so.height)->capture_default_str();
  app.add_option("--frames", so.frames)->capture_default_str();
  app.add_option("--threads", threads, "0 = all cores")->capture_default_str();
  app.add_option("--seed", seed)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (threads <= 0) threads = static_cast<int>(std::thread::hardware_concurrency());

  auto t0 = Clock::now();
  auto scene = synth::GenerateScene(so, seed);
  if (!scene.ok()) {
    std::fprintf(stderr, "%s\n", scene.status().ToString().c_str());
    return 2;
  }
  std::printf("scene: %zu objects, %zu+%zu buildings, generated (textures baked) in %.1f ms\n", scene->objects.size(),
              scene->buildings[0].size(), scene->buildings[1].size(), Seconds(t0) * 1e3);
  const int n = so.frames;
  double multi = 0, single = 0;
  for (int pass = 0; pass < 2; ++pass) {
    const int th = pass == 0 ? threads : 1;
    synth::Renderer r(&*scene, synth::RenderOptions{th});
    r.Render(0);  // warm-up
    t0 = Clock::now();
    const double cpu0 = CpuSeconds();
    size_t checksum = 0;
    synth::RenderedFrame fr;
    for (int f = 0; f < n; ++f) {
      r.RenderInto(scene->trajectory[f], &fr);
      checksum += fr.bgr.at<uint8_t>(so.height / 2, so.width / 2);
    }
    const double fps = n / Seconds(t0);
    (pass == 0 ? multi : single) = fps;
    const double cpu_ms = (CpuSeconds() - cpu0) * 1e3 / n;
    std::printf("render only, %d thread(s), %dx%d: %.1f frames/s wall (%.2f ms/frame); %.2f CPU-ms/frame, i.e. %.1f "
                "frames/s if %d idle cores [checksum %zu]\n",
                th, so.width, so.height, fps, 1e3 / fps, cpu_ms, th * 1e3 / cpu_ms, th, checksum);
  }
  std::printf("speed-up %d threads vs 1: %.2fx\n", threads, multi / single);

  synth::Renderer r1(&*scene, synth::RenderOptions{1});
  for (int cameras = 1; cameras <= 2; ++cameras) {
    std::atomic<int> next{0};
    std::atomic<size_t> bytes{0};
    t0 = Clock::now();
    const double cpu0 = CpuSeconds();
    auto work = [&] {
      synth::RenderedFrame fr;
      for (int f; (f = next.fetch_add(1)) < n;) {
        for (int cam = 0; cam < cameras; ++cam) {
          const synth::CameraState& left = scene->trajectory[f];
          r1.RenderInto(cam ? synth::RightCamera(left) : left, &fr);
          auto png = EncodePng(fr.bgr);
          auto d16 = DepthToUint16(fr.depth);
          auto dpng = EncodePng(*d16);
          bytes += png->size() + dpng->size();
        }
      }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    const double fps = n / Seconds(t0);
    const double cpu_ms = (CpuSeconds() - cpu0) * 1e3 / n;
    std::printf("render + PNG encode (image, depth), %s, frames over %d workers: %.1f frames/s (%.1f images/s), "
                "%.2f CPU-ms/frame, %.0f KiB/frame\n",
                cameras == 1 ? "image_02 only" : "image_02 + image_03", threads, fps, fps * cameras, cpu_ms,
                bytes / 1024.0 / n);
  }
  return 0;
}
