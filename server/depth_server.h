// DepthServer: the whole server assembled — metrics (and their HTTP endpoint), model
// manager, batcher, the DepthService, grpc.health.v1 and reflection on one gRPC server.
//
// Lifecycle:
//   Create()            binds the ports and serves health: live = SERVING, ready = NOT_SERVING;
//                       plaintext, TLS or mutual TLS as the options say; the live probe's
//                       thread starts (it sends frames only while ready)
//   LoadInitialModel()  loads + warms up options.model_path, then ready = SERVING; starts the
//                       model-file watcher when watch_interval_seconds > 0
//   BeginDrain()        ready = NOT_SERVING, frames refused with UNAVAILABLE
//   Shutdown()          in-flight calls get drain_grace_seconds to finish, then the batcher
//                       stops; idempotent, also run by the destructor
//
// Thread-safety: BeginDrain/Shutdown may be called from any thread (e.g. a signal watcher)
// while the server serves.
#pragma once

#include <grpcpp/server.h>
#include <prometheus/exposer.h>

#include <atomic>
#include <memory>
#include <mutex>

#include "server/config/server_options.h"
#include "server/engine/batcher.h"
#include "server/engine/depth_engine.h"
#include "server/engine/model_manager.h"
#include "server/engine/model_watcher.h"
#include "server/metrics/metrics_reporter.h"
#include "server/probe/live_probe.h"
#include "server/rpc/depth_service.h"

namespace scat::serve {

// The grpc.health.v1 service name that reports readiness ("" reports liveness).
inline constexpr const char* kReadinessService = "scatdepth.v1.DepthService";

class DepthServer {
 public:
  // INVALID_ARGUMENT for bad options, UNAVAILABLE when a port cannot be bound. `loader`
  // empty = read checkpoints from disk (tests pass one that builds a fake model).
  static StatusOr<std::unique_ptr<DepthServer>> Create(const ServerOptions& options, EstimatorLoader loader = {});
  ~DepthServer();

  // Errors of ModelManager::Load; the server stays not ready.
  Status LoadInitialModel();
  void BeginDrain();
  void Shutdown();
  // Blocks until Shutdown() has completed.
  void Wait();

  int port() const { return port_; }
  // -1 when metrics HTTP is off.
  int metrics_port() const { return metrics_port_; }
  MetricsReporter& metrics() { return *metrics_; }
  ModelManager& models() { return *models_; }
  Batcher& batcher() { return *batcher_; }
  LiveProbe& probe() { return *probe_; }
  const ServerOptions& options() const { return options_; }

 private:
  explicit DepthServer(const ServerOptions& options) : options_(options) {}
  void SetReady(bool ready);

  const ServerOptions options_;
  // Declaration order is destruction order in reverse: the gRPC server goes first.
  std::unique_ptr<MetricsReporter> metrics_;
  std::unique_ptr<prometheus::Exposer> exposer_;
  std::unique_ptr<ModelManager> models_;
  std::unique_ptr<Batcher> batcher_;
  std::unique_ptr<DepthEngine> engine_;
  std::unique_ptr<LiveProbe> probe_;
  std::unique_ptr<DepthServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<ModelWatcher> watcher_;
  int port_ = 0, metrics_port_ = -1;
  std::atomic<bool> ready_{false};  // what SetReady last set (the probe reads it)
  std::mutex shutdown_mu_;
  bool shut_down_ = false;  // guarded by shutdown_mu_
};

}  // namespace scat::serve
