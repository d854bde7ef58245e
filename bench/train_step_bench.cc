// bench-train-step: training throughput of a training step (Monodepth2 losses, R18 depth +
// R18 pose, frames [0, −1, +1], 4 scales, auto-masking, Adam; the adversarial modes add the
// generator, the second branch and the gradient surgery), on a TinyCity set rendered at the
// training size into a temp folder and read through the real data loader.
//
//   bench-train-step [--sizes 320x96,640x192] [--batch 4] [--steps 6] [--warmup 2]
//                    [--threads 0] [--workers 2] [--layouts nchw,channels_last]
//                    [--modes baseline,scat] [--precisions fp32,bf16]
//
// Per size, memory layout, precision (train.precision; bf16 only where the CPU has it, shown
// as "<layout>+bf16") and mode: images/s and the share of wall time in data waiting,
// forward, backward and optimiser; `step_x` is the step's cost relative to the baseline mode
// at the same size and layout in the same run (issue 6's target for scat: at most 2.5x).
// The baseline for the layouts and precisions is NCHW in fp32. Against eager PyTorch, measured in the same
// run: bench/compare_pytorch.sh (no constant measured elsewhere is printed here). The machine
// is shared: CPU seconds are shown next to wall time.
#include <sys/resource.h>
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "bench/bench_clock.h"
#include "core/kitti/split.h"
#include "core/model/precision.h"
#include "core/synth/dataset_writer.h"
#include "core/util/allocator.h"
#include "core/util/threads.h"
#include "trainer/data/loader.h"
#include "trainer/train/mode.h"

using namespace scat;
using namespace scat::train;
using scat::bench::Clock;
using scat::bench::CpuSeconds;
using scat::bench::MinorFaults;
using scat::bench::Seconds;

namespace {

// Inclusive time per (op, input shapes) over every thread, largest first.
void PrintOpTable(const torch::autograd::profiler::thread_event_lists& lists, int n) {
  std::map<std::string, std::pair<double, int>> rows;
  double total = 0;
  for (const auto& events : lists) {
    std::vector<const torch::autograd::profiler::LegacyEvent*> stack;
    for (const auto& e : events) {
      if (e.kindStr() == "push") {
        stack.push_back(&e);
      } else if (e.kindStr() == "pop" && !stack.empty()) {
        const auto* start = stack.back();
        stack.pop_back();
        std::ostringstream key;
        key << start->name();
        for (const auto& shape : start->shapes()) {
          key << " [";
          for (size_t d = 0; d < shape.size(); ++d) key << (d ? "," : "") << shape[d];
          key << "]";
        }
        const double ms = start->cpuElapsedUs(e) / 1e3;
        auto& row = rows[key.str()];
        row.first += ms;
        row.second += 1;
        if (stack.empty()) total += ms;
      }
    }
  }
  std::vector<std::pair<std::string, std::pair<double, int>>> sorted(rows.begin(), rows.end());
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.second.first > b.second.first; });
  std::printf("op table: %.0f ms at the top level\n", total);
  for (int i = 0; i < n && i < static_cast<int>(sorted.size()); ++i)
    std::printf("%9.1f ms %4d  %s\n", sorted[i].second.first, sorted[i].second.second, sorted[i].first.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  std::printf("%s\n", scat::ConfigureAllocator().c_str());
  CLI::App app{"bench-train-step: training throughput of the baseline step"};
  std::vector<std::string> sizes = {"320x96", "640x192"}, layouts = {"nchw", "channels_last"}, modes = {"baseline"},
                           precisions = {"fp32"};
  int batch = 4, steps = 6, warmup = 2, threads = 0, workers = 2;
  std::string profile, frame_ids_text = "0,-1,1";
  int op_table = 0;
  app.add_option("--sizes", sizes, "training sizes WxH")->delimiter(',')->capture_default_str();
  app.add_option("--layouts", layouts, "nchw, channels_last")->delimiter(',')->capture_default_str();
  app.add_option("--modes", modes, "training modes (baseline first: the step_x reference)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--precisions", precisions, "train.precision values: fp32, bf16, auto")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--batch", batch, "batch size")->capture_default_str();
  app.add_option("--steps", steps, "timed steps per case")->capture_default_str();
  app.add_option("--warmup", warmup, "untimed steps first")->capture_default_str();
  app.add_option("--threads", threads, "intra-op threads (0 = every core)")->capture_default_str();
  app.add_option("--workers", workers, "data-loading threads")->capture_default_str();
  app.add_option("--frame-ids", frame_ids_text, "data.frame_ids of the step ('s': the stereo frame)")->capture_default_str();
  app.add_option("--profile", profile, "write a chrome://tracing JSON of the last timed step of the last case");
  app.add_option("--op-table", op_table,
                 "print the N ops with the most time (by name and input shapes) in the last timed step of each case");
  CLI11_PARSE(app, argc, argv);
  ConfigureTorchThreads(threads);
  for (const auto& p : precisions) {
    if (auto parsed = ParsePrecision(p); !parsed.ok()) {
      std::fprintf(stderr, "--precisions: %s\n", parsed.status().ToString().c_str());
      return 2;
    }
  }
  auto frame_ids = ParseFrameIds(frame_ids_text);
  if (!frame_ids.ok()) {
    std::fprintf(stderr, "%s\n", frame_ids.status().ToString().c_str());
    return 2;
  }
  std::printf("frame ids %s, ", frame_ids_text.c_str());
  std::printf("threads %d, batch %d, %d timed steps after %d warm-up\n", torch::get_num_threads(), batch, steps, warmup);
  std::printf("%-8s %-14s %-9s %9s %8s %6s %6s %6s %6s %7s %9s %8s\n", "size", "layout", "mode", "img/s", "cpu_s", "data", "fwd",
              "bwd", "optim", "step_x", "vs_nchw", "faults");

  for (const auto& size : sizes) {
    int w = 0, h = 0;
    if (std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2) {
      std::fprintf(stderr, "bad size %s\n", size.c_str());
      return 2;
    }
    const std::string dir = (std::filesystem::temp_directory_path() / ("bench_train_" + size)).string();
    synth::TinyCityOptions so;
    so.output = dir;
    so.sequences = 2;
    so.frames = batch * (steps + warmup) / 2 + 4;
    so.scene.width = w;
    so.scene.height = h;
    so.test_fraction = 0;
    so.val_fraction = 0;
    if (auto s = synth::WriteTinyCity(so); !s.ok()) {
      std::fprintf(stderr, "%s\n", s.status().ToString().c_str());
      return 1;
    }
    std::vector<kitti::SplitEntry> entries;
    for (int d = 1; d <= 2; ++d)
      for (int f = 1; f + 1 < so.frames; ++f)
        entries.push_back({"2000_01_01/2000_01_01_drive_000" + std::to_string(d) + "_sync", f, 'l'});
    auto samples = KittiSamples(dir, entries, *frame_ids);
    if (!samples.ok()) {
      std::fprintf(stderr, "%s\n", samples.status().ToString().c_str());
      return 1;
    }
    DatasetOptions dopt;
    dopt.width = w;
    dopt.height = h;
    auto ds = std::make_shared<MonoDataset>(*samples, dopt);
    double nchw_rate = 0;
    for (const auto& layout : layouts)
      for (const auto& precision : precisions) {
      const bool reduced = *ParsePrecision(precision) != Precision::kFloat32;
      const std::string variant = reduced ? layout + "+bf16" : layout;
      double baseline_rate = 0;
      for (const auto& mode_name : modes) {
        TrainConfig c;
        c.mode = mode_name;
        c.width = w;
        c.height = h;
        c.batch_size = batch;
        c.channels_last = layout == "channels_last";
        c.precision = precision;
        Architecture arch;
        arch.width = w;
        arch.height = h;
        arch.kappa = EffectiveKappa(c);
        torch::manual_seed(0);
        ModeContext ctx;
        ctx.depth = DepthNet(arch);
        ctx.pose = PoseNet(18);
        ctx.config = c;
        ctx.frame_ids = *frame_ids;
        auto mode = MakeTrainingMode(ctx);
        if (!mode.ok()) {
          std::fprintf(stderr, "%s\n", mode.status().ToString().c_str());
          return 1;
        }
        LoaderOptions lo;
        lo.batch_size = batch;
        lo.num_workers = workers;
        DataLoader loader(ds, lo);
        loader.StartEpoch(0);
        double wait = 0, fwd = 0, bwd = 0, opt = 0, cpu0 = 0;
        long faults0 = 0;
        Clock::time_point t0;
        for (int i = 0; i < warmup + steps; ++i) {
          if (i == warmup) {
            t0 = Clock::now();
            cpu0 = CpuSeconds();
            faults0 = MinorFaults();
            wait = fwd = bwd = opt = 0;
          }
          double wt = 0;
          auto b = loader.Next(&wt);
          if (!b || !b->ok()) {
            std::fprintf(stderr, "data: %s\n", b ? b->status().ToString().c_str() : "ran out of batches");
            return 1;
          }
          std::unique_ptr<torch::autograd::profiler::RecordProfile> prof;
          if (!profile.empty() && i == warmup + steps - 1)
            prof = std::make_unique<torch::autograd::profiler::RecordProfile>(profile);
          const bool table = op_table > 0 && i == warmup + steps - 1;
          if (table) torch::autograd::profiler::enableProfilerLegacy({torch::profiler::impl::ProfilerState::CPU, true});
          auto st = (*mode)->Step(b->value());
          prof.reset();
          if (table) PrintOpTable(torch::autograd::profiler::disableProfilerLegacy(), op_table);
          if (!st.ok()) {
            std::fprintf(stderr, "%s\n", st.status().ToString().c_str());
            return 1;
          }
          wait += wt;
          fwd += st->forward_s;
          bwd += st->backward_s;
          opt += st->optimizer_s;
        }
        const double wall = Seconds(t0), cpu = CpuSeconds() - cpu0;
        const double faults = static_cast<double>(MinorFaults() - faults0) / steps;
        const double rate = steps * batch / wall;
        const bool base = mode_name == "baseline";
        if (layout == "nchw" && !reduced && base) nchw_rate = rate;
        if (base) baseline_rate = rate;
        std::printf("%-8s %-14s %-9s %9.2f %8.1f %5.0f%% %5.0f%% %5.0f%% %5.0f%% %7.2f %9.2f %8.0f\n", size.c_str(),
                    variant.c_str(), mode_name.c_str(), rate, cpu, 100 * wait / wall, 100 * fwd / wall, 100 * bwd / wall,
                    100 * opt / wall, baseline_rate > 0 ? baseline_rate / rate : 0.0,
                    base && nchw_rate > 0 ? rate / nchw_rate : 0.0, faults);
        std::fflush(stdout);
      }
    }
    std::filesystem::remove_all(dir);
  }
  return 0;
}
