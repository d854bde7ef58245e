// DepthClient: a C++ client of scatdepth.v1.DepthService and the server's grpc.health.v1,
// with the receive limit raised for depth maps (gRPC's default is 4 MiB) and a per-call
// deadline. It links gRPC and the generated stubs only (no LibTorch, no scat core).
//
// Thread-safety: one DepthClient may be used from many threads at once (gRPC channels and
// stubs are thread-safe).
#pragma once

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "grpc/health/v1/health.grpc.pb.h"
#include "scatdepth/v1/depth_service.grpc.pb.h"

namespace scat::client {

namespace pb = ::scatdepth::v1;

struct ClientOptions {
  // scat-serve: host:port, or any gRPC target (`dns:///name:port` resolves every address of
  // a name, e.g. a Kubernetes headless Service; `ipv4:a:p,b:q` a fixed list). Default:
  // "127.0.0.1:50051".
  std::string server = "127.0.0.1:50051";
  // gRPC's load-balancing policy over the target's addresses: "pick_first" (one connection)
  // or "round_robin" (calls spread over every ready address; one that stops is routed
  // around). Empty: gRPC's default (pick_first). Default: empty.
  std::string load_balancing;
  // Deadline of each unary call and of a whole stress test, seconds. Default: 30.
  double timeout_seconds = 30;
  // Largest message received or sent. Default: 64 MiB (the server's default).
  int max_message_bytes = 64 * 1024 * 1024;
  // Sent as "authorization: Bearer <token>" when not empty. Default: empty.
  std::string bearer_token;
  // TLS: PEM contents (not paths) of the CA that signed the server's certificate. Empty with
  // use_tls: the system's roots. Default: empty.
  std::string tls_ca_pem;
  // Mutual TLS: PEM certificate chain and private key of this client. Default: empty.
  std::string tls_cert_pem, tls_key_pem;
  // Override of the name checked against the server's certificate. Default: empty (the
  // host of `server`).
  std::string tls_server_name;
  // TLS on; implied by tls_ca_pem or tls_cert_pem being set. Default: false (plaintext).
  bool use_tls = false;
};

// Reads the PEM files of --tls-ca/--tls-cert/--tls-key into `options` (empty paths are
// skipped) and turns TLS on when any is given. False with `error` set when one cannot be
// read or only one of cert/key is given.
bool LoadTlsFiles(const std::string& ca_path, const std::string& cert_path, const std::string& key_path,
                  ClientOptions* options, std::string* error);

// "RESOURCE_EXHAUSTED" etc. for a gRPC status code.
const char* StatusCodeName(grpc::StatusCode code);
// "UNAVAILABLE: failed to connect ..." ("OK" for success).
std::string Describe(const grpc::Status& status);

class DepthClient {
 public:
  explicit DepthClient(const ClientOptions& options);

  grpc::Status Estimate(const pb::EstimateRequest& request, pb::EstimateResponse* response) const;
  // Progress messages go to `on_progress` (may be empty); the final report to `report`.
  grpc::Status StressTest(const pb::StressTestRequest& request,
                          const std::function<void(const pb::StressProgress&)>& on_progress,
                          pb::StressReport* report) const;
  grpc::Status GetModelMetadata(pb::GetModelMetadataResponse* response) const;
  grpc::Status ReloadModel(const std::string& checkpoint, pb::ReloadModelResponse* response) const;
  // The latest live-probe result (UNAVAILABLE before one has finished).
  grpc::Status GetProbeResults(pb::GetProbeResultsResponse* response) const;
  // grpc.health.v1 Check of `service` ("" = live, "scatdepth.v1.DepthService" = ready).
  grpc::Status HealthCheck(const std::string& service,
                           grpc::health::v1::HealthCheckResponse::ServingStatus* status) const;

  pb::DepthService::Stub& stub() const { return *stub_; }
  const ClientOptions& options() const { return options_; }
  // A context with this client's deadline.
  std::unique_ptr<grpc::ClientContext> NewContext() const;

 private:
  ClientOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<pb::DepthService::Stub> stub_;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_;
};

// Reads a whole file. False when it cannot be read.
bool ReadFileBytes(const std::string& path, std::string* bytes);
// Writes bytes to path.tmp and renames it into place. False on failure.
bool WriteFileAtomic(const std::string& path, const std::string& bytes);
// A NumPy .npy (format 1.0, little-endian float32, C order) of a height x width map.
std::string EncodeNpyFloat32(const std::string& raw_float32, uint32_t height, uint32_t width);

}  // namespace scat::client
