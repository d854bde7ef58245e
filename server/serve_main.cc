// scat-serve: the real-time gRPC depth server (docs/server.md).
//
//   scat-serve --model M.ckpt --port N --metrics-port M [--config FILE.yaml] ...
//
// Defaults < the YAML file < flags. SIGTERM or SIGINT: readiness off, drain_delay_seconds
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
  ServerOptions flags;
  std::string config, log_level = "info";
  auto* o_model = app.add_option("--model", flags.model_path, "checkpoint to serve (.ckpt)");
  auto* o_dir = app.add_option("--model-dir", flags.model_dir,
                               "directory ReloadModel may load from (default: the model's directory)");
  auto* o_host = app.add_option("--host", flags.host, "gRPC bind address")->capture_default_str();
  auto* o_port = app.add_option("--port", flags.port, "gRPC port (0 = any free one)")->capture_default_str();
  auto* o_mhost = app.add_option("--metrics-host", flags.metrics_host, "metrics bind address")->capture_default_str();
  auto* o_mport = app.add_option("--metrics-port", flags.metrics_port,
                                 "Prometheus /metrics port (0 = any free one, -1 = off)")
                      ->capture_default_str();
  app.add_option("--config", config, "YAML configuration file (flags override it)");
  auto* o_device = app.add_option("--device", flags.estimator.device, "cpu or cuda[:N]")->capture_default_str();
  auto* o_precision = app.add_option("--precision", flags.estimator.precision,
                                     "fp32, bf16 (CPUs with native bfloat16) or auto (bf16 where the CPU has it)")
                          ->capture_default_str();
  auto* o_batch = app.add_option("--max-batch-size", flags.batching.max_batch_size, "frames per forward pass")
                      ->capture_default_str();
  auto* o_delay = app.add_option("--max-queue-delay-us", flags.batching.max_queue_delay_us,
                                 "longest wait for a batch to fill, µs")
                      ->capture_default_str();
  auto* o_queue = app.add_option("--max-queue-size", flags.batching.max_queue_size,
                                 "live frames waiting before RESOURCE_EXHAUSTED")
                      ->capture_default_str();
  auto* o_threads = app.add_option("--inference-threads", flags.batching.inference_threads,
                                   "threads running forward passes")
                        ->capture_default_str();
  auto* o_torch = app.add_option("--torch-threads", flags.torch_threads,
                                 "LibTorch intra-op threads (0 = OMP_NUM_THREADS, else every core)")
                      ->capture_default_str();
  auto* o_pixels = app.add_option("--max-pixels", flags.max_pixels, "largest frame, width x height")
                       ->capture_default_str();
  auto* o_msg = app.add_option("--max-message-bytes", flags.max_message_bytes, "largest gRPC message")
                    ->capture_default_str();
  auto* o_age = app.add_option("--max-connection-age-seconds", flags.max_connection_age_seconds,
                               "close client connections after this long so clients re-resolve (0 = never)")
                    ->capture_default_str();
  auto* o_grace = app.add_option("--drain-grace-seconds", flags.drain_grace_seconds,
                                 "time in-flight calls get on SIGTERM")
                      ->capture_default_str();
  auto* o_warm = app.add_option("--warmup-runs", flags.warmup_runs, "forward passes before ready")
                     ->capture_default_str();
  auto* o_token = app.add_option("--auth-token-file", flags.auth_token_file,
                                 "file with the bearer token clients must send (default: no authentication)");
  auto* o_scope = app.add_option("--auth-scope", flags.auth_scope, "RPCs needing the token: all or admin")
                      ->capture_default_str();
  auto* o_watch = app.add_option("--watch-interval-seconds", flags.watch_interval_seconds,
                                 "poll the model file and reload it when it changes (0 = off)")
                      ->capture_default_str();
  auto* o_cert = app.add_option("--tls-cert", flags.tls_cert_file, "PEM certificate chain (TLS on)");
  auto* o_key = app.add_option("--tls-key", flags.tls_key_file, "PEM private key of --tls-cert");
  auto* o_ca = app.add_option("--tls-client-ca", flags.tls_client_ca_file,
                              "PEM CA that client certificates must chain to (mutual TLS)");
  auto* o_req = app.add_flag("--tls-require-client-cert", flags.tls_require_client_cert,
                             "refuse clients without a valid certificate");
  auto* o_pint = app.add_option("--probe-interval-seconds", flags.probe.interval_seconds,
                                "live robustness probe every N s (0 = off)")
                     ->capture_default_str();
  auto* o_pdir = app.add_option("--probe-canary-dir", flags.probe.canary_dir, "folder of canary frames for the probe");
  auto* o_pmrr = app.add_option("--probe-min-mrr", flags.probe.min_mrr, "warn when the probe's mRR (x100) is below")
                     ->capture_default_str();
  app.add_option("--log-level", log_level, "trace, debug (one line per request), info, warn, error")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(log_level));

  ServerOptions options;
  if (!config.empty()) {
    if (Status s = ApplyYamlFile(config, &options); !s.ok()) {
      spdlog::error("event=startup_failed error=\"{}\"", s.ToString());
      return 2;
    }
  }
  // Flags given on the command line override the file.
  auto given = [](CLI::Option* o) { return o->count() > 0; };
  if (given(o_model)) options.model_path = flags.model_path;
  if (given(o_dir)) options.model_dir = flags.model_dir;
  if (given(o_host)) options.host = flags.host;
  if (given(o_port)) options.port = flags.port;
  if (given(o_mhost)) options.metrics_host = flags.metrics_host;
  if (given(o_mport)) options.metrics_port = flags.metrics_port;
  if (given(o_device)) options.estimator.device = flags.estimator.device;
  if (given(o_precision)) options.estimator.precision = flags.estimator.precision;
  if (given(o_batch)) options.batching.max_batch_size = flags.batching.max_batch_size;
  if (given(o_delay)) options.batching.max_queue_delay_us = flags.batching.max_queue_delay_us;
  if (given(o_queue)) options.batching.max_queue_size = flags.batching.max_queue_size;
  if (given(o_threads)) options.batching.inference_threads = flags.batching.inference_threads;
  if (given(o_torch)) options.torch_threads = flags.torch_threads;
  if (given(o_pixels)) options.max_pixels = flags.max_pixels;
  if (given(o_msg)) options.max_message_bytes = flags.max_message_bytes;
  if (given(o_grace)) options.drain_grace_seconds = flags.drain_grace_seconds;
  if (given(o_age)) options.max_connection_age_seconds = flags.max_connection_age_seconds;
  if (given(o_warm)) options.warmup_runs = flags.warmup_runs;
  if (given(o_token)) options.auth_token_file = flags.auth_token_file;
  if (given(o_scope)) options.auth_scope = flags.auth_scope;
  if (given(o_watch)) options.watch_interval_seconds = flags.watch_interval_seconds;
  if (given(o_cert)) options.tls_cert_file = flags.tls_cert_file;
  if (given(o_key)) options.tls_key_file = flags.tls_key_file;
  if (given(o_ca)) options.tls_client_ca_file = flags.tls_client_ca_file;
  if (given(o_req)) options.tls_require_client_cert = flags.tls_require_client_cert;
  if (given(o_pint)) options.probe.interval_seconds = flags.probe.interval_seconds;
  if (given(o_pdir)) options.probe.canary_dir = flags.probe.canary_dir;
  if (given(o_pmrr)) options.probe.min_mrr = flags.probe.min_mrr;
  if (Status s = options.Validate(); !s.ok()) {
    spdlog::error("event=startup_failed error=\"{}\"", s.ToString());
    return 2;
  }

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
