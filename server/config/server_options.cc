#include "server/config/server_options.h"

#include <filesystem>
#include <functional>

#include "core/io/file.h"

namespace scat::serve {
namespace {

using Table = OptionTable<ServerOptions>;

template <typename T>
Table::Option F(std::string key, T ServerOptions::*member, std::string flag, std::string description) {
  return Table::Field(std::move(key), member, std::move(description), std::move(flag));
}
Table::Option At(std::string key, std::function<OptionField(ServerOptions&)> field, std::string flag,
                 std::string description) {
  return Table::At(std::move(key), std::move(field), std::move(description), std::move(flag));
}

std::vector<Table::Option> Options() {
  using O = ServerOptions;
  return {
      F("model.path", &O::model_path, "--model", "checkpoint served at start (required)"),
      F("model.dir", &O::model_dir, "--model-dir", "where `ReloadModel` may load from; empty = the model's directory"),
      At("model.device", [](O& o) -> OptionField { return &o.estimator.device; }, "--device", "`cpu`, `cuda[:N]`"),
      At("model.fast_path", [](O& o) -> OptionField { return &o.estimator.fast_path; }, "",
         "`InferenceDepthNet` fast path on CPU"),
      At("model.precision", [](O& o) -> OptionField { return &o.estimator.precision; }, "--precision",
         "`fp32`, `bf16` (only on CPUs with AVX-512 BF16 or AMX-BF16, detected at start; refused elsewhere with "
         "FAILED_PRECONDITION) or `auto` (bf16 where the CPU has it). bf16 is about 0.43x the fp32 forward time at "
         "640x192 on an avx512_bf16 VM, with abs_rel within 1 % relative of fp32 on real frames (docs/benchmarks.md). "
         "Reported by `GetModelMetadata` (`precision`), `scat-client info` and the `precision` label of "
         "`scat_model_info`"),
      At("model.flip_average", [](O& o) -> OptionField { return &o.estimator.flip_average; }, "--flip-average",
         "average each frame's disparity with its mirror image's (Monodepth2's post-processing: the previous default's "
         "abs_rel on the real KITTI clip 0.268 → 0.264, δ<1.25 0.560 → 0.567); every forward does twice the work, "
         "so latency and capacity roughly double and halve"),
      F("model.warmup_runs", &O::warmup_runs, "--warmup-runs", "forward passes before ready (the first also validates)"),
      At("model.input_width", [](O& o) -> OptionField { return &o.estimator.input_width; }, "",
         "network input width; 0 = the checkpoint's"),
      At("model.input_height", [](O& o) -> OptionField { return &o.estimator.input_height; }, "",
         "network input height; 0 = the checkpoint's"),
      F("model.watch_interval_seconds", &O::watch_interval_seconds, "--watch-interval-seconds",
        "poll the served file's mtime, size and inode this often (0 = off); a change that holds for one more poll "
        "triggers the same validated reload as `ReloadModel` (empty checkpoint): a bad file is refused "
        "(`scat_model_reloads_total{result=\"refused\"}`, warning logged), the old model keeps serving, and that "
        "file version is not retried. Replace files by rename for an atomic switch"),
      F("server.host", &O::host, "--host", "gRPC bind address"),
      F("server.port", &O::port, "--port", "gRPC port (0 = any free one; logged)"),
      F("server.max_message_bytes", &O::max_message_bytes, "--max-message-bytes",
        "largest request/response, bytes (64 MiB)"),
      F("server.max_pixels", &O::max_pixels, "--max-pixels", "largest frame, width × height"),
      F("server.max_concurrent_streams", &O::max_concurrent_streams, "", "HTTP/2 streams per connection"),
      F("server.max_connection_age_seconds", &O::max_connection_age_seconds, "--max-connection-age-seconds",
        "close each client connection after about this long (GOAWAY, then `drain_grace_seconds` for its calls) so "
        "clients re-resolve and find new replicas; 0 = never"),
      F("server.stream_window", &O::stream_window, "", "frames in flight per `EstimateStream`"),
      F("server.drain_grace_seconds", &O::drain_grace_seconds, "--drain-grace-seconds",
        "SIGTERM: time in-flight calls get"),
      F("server.drain_delay_seconds", &O::drain_delay_seconds, "",
        "SIGTERM: readiness off and new frames refused (UNAVAILABLE) at once; this long after that, the server "
        "shuts down (in-flight calls then get `drain_grace_seconds`)"),
      F("server.torch_threads", &O::torch_threads, "--torch-threads",
        "LibTorch intra-op threads (`ConfigureTorchThreads`); 0 = OMP_NUM_THREADS, else every core"),
      F("server.auth_token_file", &O::auth_token_file, "--auth-token-file",
        "file with the bearer token (`authorization: Bearer <token>`); empty = no authentication"),
      F("server.auth_scope", &O::auth_scope, "--auth-scope",
        "`all` DepthService RPCs or `admin` (ReloadModel) only; grpc.health.v1 is always open"),
      F("server.tls_cert_file", &O::tls_cert_file, "--tls-cert",
        "PEM certificate chain: gRPC over TLS with `tls_key_file` (both or neither); empty = plaintext"),
      F("server.tls_key_file", &O::tls_key_file, "--tls-key", "PEM private key of `tls_cert_file`"),
      F("server.tls_client_ca_file", &O::tls_client_ca_file, "--tls-client-ca",
        "PEM CA for client certificates (mutual TLS); needs the two above"),
      F("server.tls_require_client_cert", &O::tls_require_client_cert, "--tls-require-client-cert",
        "with a client CA: refuse clients without a certificate that chains to it (else verify one when presented)"),
      At("batching.max_batch_size", [](O& o) -> OptionField { return &o.batching.max_batch_size; }, "--max-batch-size",
         "frames per forward pass"),
      At("batching.max_queue_delay_us", [](O& o) -> OptionField { return &o.batching.max_queue_delay_us; },
         "--max-queue-delay-us", "longest wait for a batch to fill, µs (0 = run what is queued)"),
      At("batching.max_queue_size", [](O& o) -> OptionField { return &o.batching.max_queue_size; }, "--max-queue-size",
         "live frames waiting before RESOURCE_EXHAUSTED"),
      At("batching.max_background_queue_size", [](O& o) -> OptionField { return &o.batching.max_background_queue_size; },
         "", "stress-test frames waiting"),
      At("batching.inference_threads", [](O& o) -> OptionField { return &o.batching.inference_threads; },
         "--inference-threads", "threads running forward passes"),
      At("batching.probe_idle_us", [](O& o) -> OptionField { return &o.batching.probe_idle_us; }, "",
         "shortest quiet time of live traffic before a probe frame may start, µs (see Engine)"),
      F("metrics.host", &O::metrics_host, "--metrics-host", "metrics bind address"),
      F("metrics.port", &O::metrics_port, "--metrics-port", "`/metrics` port (0 = any free one, -1 = off)"),
      At("probe.interval_seconds", [](O& o) -> OptionField { return &o.probe.interval_seconds; },
         "--probe-interval-seconds",
         "live robustness probe: seconds from the end of one run to the start of the next (the first starts once "
         "ready); 0 = off"),
      At("probe.canary_dir", [](O& o) -> OptionField { return &o.probe.canary_dir; }, "--probe-canary-dir",
         "folder of canary frames (PNG/JPEG, name order; `<stem>_depth.png` beside every frame = uint16 ground "
         "truth, metres × 256). Empty: the probe is skipped with a log line"),
      At("probe.max_canary_frames", [](O& o) -> OptionField { return &o.probe.max_canary_frames; }, "",
         "at most this many frames (the first in name order)"),
      At("probe.corruptions", [](O& o) -> OptionField { return &o.probe.corruptions; }, "",
         "corruption names, or `[all]` (the rules of every robustness sweep: each once, run in Table 1 order)"),
      At("probe.severities", [](O& o) -> OptionField { return &o.probe.severities; }, "", "severities 1-5, each once"),
      At("probe.min_mrr", [](O& o) -> OptionField { return &o.probe.min_mrr; }, "--probe-min-mrr",
         "log a warning (`event=probe_mrr_low`) when mRR (×100, as reported) falls below; 0 = never"),
      At("probe.seed", [](O& o) -> OptionField { return &o.probe.seed; }, "", "corruption seed"),
  };
}

}  // namespace

const OptionTable<ServerOptions>& ServerOptionTable() {
  static const auto* table = new OptionTable<ServerOptions>("scat-serve", Options());
  return *table;
}

Status ServerOptions::Validate() const {
  if (model_path.empty()) return InvalidArgumentError("model path is required (--model or model.path)");
  if (auto p = ParsePrecision(estimator.precision); !p.ok()) return p.status().WithContext("model.precision");
  if (port < 0 || port > 65535) return InvalidArgumentError("port must be in 0-65535");
  if (metrics_port < -1 || metrics_port > 65535) return InvalidArgumentError("metrics port must be in -1-65535");
  if (max_message_bytes < 1024 || max_message_bytes > (1LL << 31) - 1)
    return InvalidArgumentError("max_message_bytes must be in 1 KiB - 2 GiB");
  if (max_pixels < 1) return InvalidArgumentError("max_pixels must be positive");
  if (max_concurrent_streams < 1) return InvalidArgumentError("max_concurrent_streams must be at least 1");
  if (!(max_connection_age_seconds >= 0 && max_connection_age_seconds <= 86400 * 365))
    return InvalidArgumentError("max_connection_age_seconds must be in 0 - 1 year (0 = never)");
  if (stream_window < 1) return InvalidArgumentError("stream_window must be at least 1");
  if (drain_grace_seconds < 0 || drain_delay_seconds < 0)
    return InvalidArgumentError("drain times must not be negative");
  if (warmup_runs < 1) return InvalidArgumentError("warmup_runs must be at least 1");
  if (torch_threads < 0) return InvalidArgumentError("torch_threads must not be negative");
  if (auth_scope != "all" && auth_scope != "admin")
    return InvalidArgumentError("auth_scope must be 'all' or 'admin', got '" + auth_scope + "'");
  if (watch_interval_seconds < 0) return InvalidArgumentError("watch_interval_seconds must not be negative");
  if (tls_cert_file.empty() != tls_key_file.empty())
    return InvalidArgumentError("tls_cert_file and tls_key_file go together (both or neither)");
  if (!tls_client_ca_file.empty() && tls_cert_file.empty())
    return InvalidArgumentError("tls_client_ca_file needs TLS (tls_cert_file and tls_key_file)");
  if (tls_require_client_cert && tls_client_ca_file.empty())
    return InvalidArgumentError("tls_require_client_cert needs tls_client_ca_file");
  if (batching.probe_idle_us < 0) return InvalidArgumentError("probe_idle_us must not be negative");
  RETURN_IF_ERROR(probe.Validate());
  return Status::Ok();
}

Status ApplyYamlText(const std::string& text, ServerOptions* options) {
  return ServerOptionTable().ApplyYaml(options, text).WithContext("config");
}

Status ApplyYamlFile(const std::string& path, ServerOptions* options) {
  if (!std::filesystem::exists(path)) return NotFoundError("config file not found: " + path);
  ASSIGN_OR_RETURN(const std::string text, ReadFile(path));
  return ServerOptionTable().ApplyYaml(options, text).WithContext("config " + path);
}

}  // namespace scat::serve
