// ServerOptions: every setting of scat-serve, with its default, and its YAML form.
//
// Precedence: these defaults < the YAML file (--config) < command-line flags. YAML layout
// (every key optional; an unknown key is an error, so a typo never goes unnoticed):
//
//   model:    { path: M.ckpt, dir: models/, device: cpu, fast_path: true, precision: fp32, warmup_runs: 2,
//               input_width: 0, input_height: 0, watch_interval_seconds: 0 }
//   server:   { host: 0.0.0.0, port: 50051, max_message_bytes: 67108864,
//               max_pixels: 16777216, max_concurrent_streams: 100, max_connection_age_seconds: 0,
//               stream_window: 4,
//               drain_grace_seconds: 30, drain_delay_seconds: 0, torch_threads: 0,
//               auth_token_file: "", auth_scope: all, tls_cert_file: "", tls_key_file: "",
//               tls_client_ca_file: "", tls_require_client_cert: false }
//   batching: { max_batch_size: 8, max_queue_delay_us: 0, max_queue_size: 64,
//               max_background_queue_size: 256, inference_threads: 1, probe_idle_us: 100000 }
//   metrics:  { host: 0.0.0.0, port: 9090 }
//   probe:    { interval_seconds: 0, canary_dir: "", max_canary_frames: 4,
//               corruptions: [fog, motion_blur, gaussian_noise, jpeg_compression],
//               severities: [1, 3, 5], min_mrr: 0, seed: 42 }
#pragma once

#include <cstdint>
#include <string>

#include "core/estimator/depth_estimator.h"
#include "core/util/option_table.h"
#include "core/util/status.h"
#include "server/engine/batcher.h"
#include "server/probe/live_probe.h"

namespace scat::serve {

struct ServerOptions {
  // --- model
  // Checkpoint served at start (required). Default: empty.
  std::string model_path;
  // Directory ReloadModel may load from; empty = the directory of model_path. Default: empty.
  std::string model_dir;
  // Forward passes before ready. Default: 2.
  int warmup_runs = 2;
  // Device, fast path, precision (fp32 | bf16 | auto) and network size. Default: cpu, fast
  // path on, fp32, the checkpoint's size.
  DepthEstimatorOptions estimator;
  // Poll the served checkpoint file (mtime, size, inode) this often and reload it, validated
  // like ReloadModel, when it changed; 0 = no watching. Seconds. Default: 0 (off).
  double watch_interval_seconds = 0;

  // --- server
  // Address the gRPC server binds. Default: "0.0.0.0".
  std::string host = "0.0.0.0";
  // gRPC port; 0 picks a free one (see DepthServer::port()). Default: 50051.
  int port = 50051;
  // Largest request and response message, bytes (gRPC's own default is 4 MiB, too small for
  // depth maps). Default: 64 MiB.
  int64_t max_message_bytes = 64LL * 1024 * 1024;
  // Largest frame, width x height; larger ones get OUT_OF_RANGE. Default: 16 Mpixel.
  int64_t max_pixels = 16LL * 1024 * 1024;
  // HTTP/2 streams per connection. Default: 100.
  int max_concurrent_streams = 100;
  // Close each client connection after about this long (gRPC's GOAWAY, with
  // drain_grace_seconds for the calls on it to finish), so that clients re-resolve the name
  // and find pods added since they connected (docs/deploy.md, scaling out); 0 = never.
  // Seconds. Default: 0 (off).
  double max_connection_age_seconds = 0;
  // Frames of one EstimateStream in flight at once; the stream reads no further request
  // until the oldest is answered (flow control). Default: 4.
  int stream_window = 4;
  // SIGTERM: time granted to in-flight calls before they are cancelled, seconds. Default: 30.
  double drain_grace_seconds = 30;
  // SIGTERM: time between readiness going off and refusing new calls, for load balancers
  // to notice, seconds. Default: 0.
  double drain_delay_seconds = 0;
  // LibTorch intra-op threads, set once by scat-serve's main (core/util/threads.h); 0 means
  // OMP_NUM_THREADS when set, else every hardware thread. Default: 0.
  int torch_threads = 0;
  // File holding the bearer token clients must send ("authorization: Bearer <token>");
  // surrounding whitespace is ignored. Empty: no authentication. Default: empty.
  std::string auth_token_file;
  // Which RPCs need the token: "all" (every DepthService RPC) or "admin" (ReloadModel only).
  // grpc.health.v1 never does (load balancers probe it). Default: "all".
  std::string auth_scope = "all";
  // TLS: PEM certificate chain and private key of the server. Both empty: plaintext gRPC.
  // Default: empty.
  std::string tls_cert_file, tls_key_file;
  // PEM CA bundle that client certificates are verified against (mutual TLS). Empty: client
  // certificates are not asked for. Default: empty.
  std::string tls_client_ca_file;
  // With a client CA: refuse clients without a valid certificate (else a certificate is
  // verified when presented but not required). Default: false.
  bool tls_require_client_cert = false;

  // --- batching
  BatcherOptions batching;

  // --- live robustness probe
  ProbeOptions probe;

  // --- metrics
  // Address of the Prometheus endpoint. Default: "0.0.0.0".
  std::string metrics_host = "0.0.0.0";
  // Port of http://host:port/metrics; 0 picks a free one, -1 turns metrics HTTP off.
  // Default: 9090.
  int metrics_port = 9090;

  // INVALID_ARGUMENT naming the first bad field.
  Status Validate() const;
};

// Every option of scat-serve with its YAML key, flag, default and description: YAML files,
// the flags, `--set`, `--help`, `--print-config` and the options table of docs/server.md all
// come from it (core/util/option_table.h; a test keeps the docs equal to Markdown()).
const OptionTable<ServerOptions>& ServerOptionTable();

// Applies the YAML file at `path` over `options` (nested sections or dotted keys). NOT_FOUND
// for a missing file, INVALID_ARGUMENT for bad YAML, an unknown key or an ill-typed value.
Status ApplyYamlFile(const std::string& path, ServerOptions* options);
// The same from YAML text (tests).
Status ApplyYamlText(const std::string& text, ServerOptions* options);

}  // namespace scat::serve
