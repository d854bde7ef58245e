// scat-train: self-supervised depth training (Monodepth2 losses; SCAT modes to come).
//
//   scat-train --data DIR [--config FILE.yaml] [--set key=value ...] [--output DIR]
//   scat-train --resume --output DIR [--set key=value ...]
//   scat-train --plot --output DIR          (re-draw DIR/loss.png from DIR/log.jsonl)
//   scat-train --nproc 2 --data DIR ...     (data-parallel on this machine: 2 ranks)
//   RANK=r WORLD_SIZE=n MASTER_ADDR=host MASTER_PORT=p scat-train ...   (one rank, as torchrun)
//
// Every option has a dotted key, a default and a description (listed by --help and in
// docs/training.md); YAML files give them as nested maps, --set overrides the file.
// Ctrl-C (SIGINT) or SIGTERM saves last.ckpt and exits with 130; --resume continues it.
// Exit codes: 0 done, 1 a training error, 2 bad arguments or data, 130 interrupted.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <unistd.h>

#include "core/util/allocator.h"
#include "trainer/train/config.h"
#include "trainer/train/distributed.h"
#include "trainer/train/local_ranks.h"
#include "trainer/train/progress.h"
#include "trainer/train/trainer.h"

using namespace scat;
using namespace scat::train;

namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int) {
  if (g_stop.exchange(true)) _exit(130);  // a second Ctrl-C does not wait
}

}  // namespace

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  CLI::App app{"scat-train: self-supervised monocular depth training"};
  std::string config_file, data, output;
  std::vector<std::string> overrides;
  bool resume = false, plot_only = false, print_config = false;
  int nproc = 0;
  app.add_option("--config", config_file, "YAML configuration file");
  app.add_option("--set", overrides, "override one option: key=value (repeatable)");
  app.add_option("--data", data, "dataset root (same as --set data.root=DIR)");
  app.add_option("--output", output, "run folder (same as --set output.dir=DIR)");
  app.add_flag("--resume", resume, "continue the run in --output from its last.ckpt");
  app.add_flag("--plot", plot_only, "only re-draw <output>/loss.png from <output>/log.jsonl");
  app.add_flag("--print-config", print_config, "print the effective configuration as YAML and exit");
  app.add_option("--nproc", nproc,
                 "start this many data-parallel ranks on this machine (c10d/Gloo on loopback); train.batch_size is the "
                 "global batch");
  app.footer(TrainOptions().Help());
  CLI11_PARSE(app, argc, argv);

  auto fail = [](const Status& s, int code) {
    spdlog::error("{}", s.ToString());
    return code;
  };

  TrainConfig config;
  if (resume) {
    if (output.empty()) return fail(InvalidArgumentError("--resume needs --output DIR (the run folder)"), 2);
    auto c = Trainer::ResumeConfig(output, overrides);
    if (!c.ok()) return fail(c.status(), 2);
    config = *c;
  } else {
    if (!config_file.empty()) {
      if (Status s = LoadConfigFile(&config, config_file); !s.ok()) return fail(s, 2);
    }
    // Through SetOption, so that --data and --output get the same checks as --set.
    if (!data.empty()) {
      if (Status s = SetOption(&config, "data.root", data); !s.ok()) return fail(s, 2);
    }
    if (!output.empty()) {
      if (Status s = SetOption(&config, "output.dir", output); !s.ok()) return fail(s, 2);
    }
    for (const auto& o : overrides) {
      if (Status s = ApplyOverride(&config, o); !s.ok()) return fail(s, 2);
    }
  }
  if (print_config) {
    std::fputs(ConfigToYaml(config).c_str(), stdout);
    return 0;
  }
  if (plot_only) {
    auto records = ReadJsonl(config.output_dir + "/log.jsonl");
    if (!records.ok()) return fail(records.status(), 2);
    if (Status s = WriteLossPlot(config.output_dir + "/loss.png", *records, config.mode + " training loss"); !s.ok()) {
      return fail(s, 1);
    }
    spdlog::info("wrote {}/loss.png", config.output_dir);
    return 0;
  }

  if (nproc > 0) {  // the launcher: the same command line for every rank, without --nproc
    std::vector<std::string> child;
    for (int i = 0; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--nproc") {
        ++i;
        continue;
      }
      if (a.rfind("--nproc=", 0) == 0) continue;
      child.push_back(a);
    }
    auto code = RunLocalRanks(nproc, child, config.threads != 0);
    if (!code.ok()) return fail(code.status(), 2);
    return *code;
  }
  auto dist = DistributedOptionsFromEnv();
  if (!dist.ok()) return fail(dist.status(), 2);
  if (dist->world_size > 1) {
    spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [rank " + std::to_string(dist->rank) + "] [%l] %v");
    if (dist->rank != 0) spdlog::set_level(spdlog::level::warn);  // rank 0 reports for the run
  }
  auto trainer = Trainer::Create(config, *dist);
  if (!trainer.ok()) return fail(trainer.status(), 2);
  if (resume) {
    if (Status s = (*trainer)->Resume(); !s.ok()) return fail(s, 2);
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  spdlog::info("training {} R{} at {}x{}, batch {}, {} steps in total, run folder {}", config.mode, config.num_layers,
               config.width, config.height, config.batch_size, (*trainer)->total_steps(), config.output_dir);
  auto summary = (*trainer)->Run(&g_stop);
  if (!summary.ok()) return fail(summary.status(), 1);
  spdlog::info("{} at step {}: {:.2f} images/s, {:.0f}% waiting for data, {:.0f} s", summary->interrupted ? "stopped" : "done",
               summary->steps, summary->images_per_s, 100 * summary->data_wait_share, summary->seconds);
  if (summary->best_value) spdlog::info("best {}: {:.4f} ({}/best.ckpt)", config.best_metric, *summary->best_value, config.output_dir);
  return summary->interrupted ? 130 : 0;
}
