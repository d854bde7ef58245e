// DepthServiceImpl: the scatdepth.v1.DepthService handlers (gRPC's synchronous API: each
// call runs in a thread of gRPC's pool and blocks on the batcher).
//
// Every handler goes through one wrapper that counts the call in flight, times it,
// converts its scat::Status to grpc::Status (rpc/grpc_status.h) and reports it to the
// metrics; handlers themselves return scat::Status.
//
// Thread-safety: all handlers run concurrently. The service does not own the engine, the
// model manager or the metrics; they must outlive it.
#pragma once

#include <atomic>
#include <functional>

#include "scatdepth/v1/depth_service.grpc.pb.h"
#include "server/config/server_options.h"
#include "server/engine/depth_engine.h"
#include "server/engine/model_manager.h"
#include "server/metrics/metrics_reporter.h"
#include "server/probe/live_probe.h"

namespace scat::serve {

class DepthServiceImpl final : public ::scatdepth::v1::DepthService::Service {
 public:
  // `auth_token` empty: no authentication. `probe` may be null (GetProbeResults then
  // answers UNAVAILABLE).
  DepthServiceImpl(const ServerOptions& options, std::string auth_token, DepthEngine* engine, ModelManager* models,
                   MetricsReporter* metrics, const LiveProbe* probe = nullptr)
      : options_(options),
        auth_token_(std::move(auth_token)),
        engine_(engine),
        models_(models),
        metrics_(metrics),
        probe_(probe) {}

  // Readiness: frames are refused with UNAVAILABLE until ready and once draining.
  void SetReady(bool ready) { ready_ = ready; }
  void SetDraining() { draining_ = true; }
  bool ready() const { return ready_ && !draining_; }

  grpc::Status Estimate(grpc::ServerContext* ctx, const ::scatdepth::v1::EstimateRequest* req,
                        ::scatdepth::v1::EstimateResponse* resp) override;
  grpc::Status EstimateStream(
      grpc::ServerContext* ctx,
      grpc::ServerReaderWriter<::scatdepth::v1::StreamResponse, ::scatdepth::v1::EstimateRequest>* stream) override;
  grpc::Status StressTest(grpc::ServerContext* ctx, const ::scatdepth::v1::StressTestRequest* req,
                          grpc::ServerWriter<::scatdepth::v1::StressTestResponse>* writer) override;
  grpc::Status GetModelMetadata(grpc::ServerContext* ctx, const ::scatdepth::v1::GetModelMetadataRequest* req,
                                ::scatdepth::v1::GetModelMetadataResponse* resp) override;
  grpc::Status ServerLive(grpc::ServerContext* ctx, const ::scatdepth::v1::ServerLiveRequest* req,
                          ::scatdepth::v1::ServerLiveResponse* resp) override;
  grpc::Status ServerReady(grpc::ServerContext* ctx, const ::scatdepth::v1::ServerReadyRequest* req,
                           ::scatdepth::v1::ServerReadyResponse* resp) override;
  grpc::Status ModelReady(grpc::ServerContext* ctx, const ::scatdepth::v1::ModelReadyRequest* req,
                          ::scatdepth::v1::ModelReadyResponse* resp) override;
  grpc::Status ReloadModel(grpc::ServerContext* ctx, const ::scatdepth::v1::ReloadModelRequest* req,
                           ::scatdepth::v1::ReloadModelResponse* resp) override;
  grpc::Status GetProbeResults(grpc::ServerContext* ctx, const ::scatdepth::v1::GetProbeResultsRequest* req,
                               ::scatdepth::v1::GetProbeResultsResponse* resp) override;

 private:
  // Which calls need the bearer token (ServerOptions::auth_scope).
  enum class Access { kUser, kAdmin };
  grpc::Status Handle(grpc::ServerContext* ctx, const char* method, Access access,
                      const std::function<Status()>& body);
  // OK, or UNAUTHENTICATED when a token is configured for this access and missing/wrong.
  grpc::Status Authenticate(const grpc::ServerContext* ctx, Access access) const;
  Status CheckServing() const;
  // The frame request of one EstimateRequest (decoded; raw frames point into `req`).
  StatusOr<FrameRequest> ToFrameRequest(grpc::ServerContext* ctx, const ::scatdepth::v1::EstimateRequest& req) const;

  const ServerOptions options_;
  const std::string auth_token_;
  DepthEngine* engine_;
  ModelManager* models_;
  MetricsReporter* metrics_;
  const LiveProbe* probe_;
  std::atomic<bool> ready_{false};
  std::atomic<bool> draining_{false};
};

}  // namespace scat::serve
