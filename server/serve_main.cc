// scat-serve: the real-time gRPC depth server (docs/server.md).
//
//   scat-serve --model M.ckpt --port N --metrics-port M [--config FILE.yaml] [--set key=value] ...
//   scat-serve --print-config [...]        (the effective configuration as YAML)
//
// Defaults < the YAML file < flags < --set. SIGTERM or SIGINT: readiness off, drain_delay_seconds
// later stop taking calls, in-flight calls get drain_grace_seconds, exit 0. Exit 2 for bad
// options or a model that does not load, 1 when a port cannot be bound.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <csignal>
#include <thread>

#include "core/util/allocator.h"
#include "core/util/threads.h"
#include "server/config/server_options.h"
#include "server/depth_server.h"

using namespace scat;
using namespace scat::serve;

int main(int argc, char** argv) {
  const std::string allocator = scat::ConfigureAllocator();
  CLI::App app{"scat-serve: real-time monocular depth over gRPC"};
  // Every option comes from one table (ServerOptionTable): its flags, YAML keys, --set,
  // --help's list and --print-config.
  const auto& table = ServerOptionTable();
  const auto& info = table.Info();
  std::vector<std::string> flag_text(info.size());
  std::vector<CLI::Option*> flag_option(info.size(), nullptr);
  for (size_t i = 0; i < info.size(); ++i) {
    if (info[i].flag.empty()) continue;
    const std::string help = info[i].description + " (" + info[i].key + ")";
    flag_option[i] = info[i].type == OptionType::kBool ? app.add_flag(info[i].flag, help)
                                                         : app.add_option(info[i].flag, flag_text[i], help);
  }
  std::string config, log_level = "info";
  std::vector<std::string> overrides;
  bool print_config = false;
  app.add_option("--config", config, "YAML configuration file (flags and --set override it)");
  app.add_option("--set", overrides, "override one option: key=value (repeatable; keys below)");
  app.add_flag("--print-config", print_config, "print the effective configuration as YAML and exit");
  app.add_option("--log-level", log_level, "trace, debug (one line per request), info, warn, error")
      ->capture_default_str();
  app.footer(table.Help());
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(log_level));

  auto startup_failed = [](const Status& s) {
    spdlog::error("event=startup_failed error=\"{}\"", s.ToString());
    return 2;
  };
  // Defaults < the YAML file < flags < --set.
  ServerOptions options;
  if (!config.empty()) {
    if (Status s = ApplyYamlFile(config, &options); !s.ok()) return startup_failed(s);
  }
  for (size_t i = 0; i < info.size(); ++i) {
    if (flag_option[i] == nullptr || flag_option[i]->count() == 0) continue;
    const std::string text = info[i].type == OptionType::kBool ? "true" : flag_text[i];
    if (Status s = table.Set(&options, info[i].key, text); !s.ok()) return startup_failed(s.WithContext(info[i].flag));
  }
  for (const auto& o : overrides) {
    if (Status s = table.ApplyOverride(&options, o); !s.ok()) return startup_failed(s.WithContext("--set"));
  }
  if (print_config) {
    std::fputs(table.ToYaml(options).c_str(), stdout);
    return 0;
  }
  if (Status s = options.Validate(); !s.ok()) return startup_failed(s);

  const int torch_threads = ConfigureTorchThreads(options.torch_threads);
  spdlog::info("event=torch_threads threads={}", torch_threads);
  spdlog::info("event=allocator policy=\"{}\"", allocator);

  // Block the stop signals before any thread starts, so that only sigwait() sees them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  auto server = DepthServer::Create(options);
  if (!server.ok()) {
    spdlog::error("event=startup_failed error=\"{}\"", server.status().ToString());
    return 1;
  }
  DepthServer& srv = **server;
  // Watch for signals while the model loads, so a SIGTERM during loading also stops cleanly.
  std::thread watcher([&] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    if (sig == 0) return;
    spdlog::info("event=signal signal={} grace_s={}", sig, options.drain_grace_seconds);
    srv.BeginDrain();
    if (options.drain_delay_seconds > 0)
      std::this_thread::sleep_for(std::chrono::duration<double>(options.drain_delay_seconds));
    srv.Shutdown();
  });
  if (Status s = srv.LoadInitialModel(); !s.ok()) {
    spdlog::error("event=startup_failed error=\"{}\"", s.ToString());
    pthread_kill(watcher.native_handle(), SIGTERM);
    watcher.join();
    return 2;
  }
  srv.Wait();
  watcher.join();
  return 0;
}
