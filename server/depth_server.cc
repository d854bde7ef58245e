#include "server/depth_server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>

#include "grpc/health/v1/health.pb.h"

namespace scat::serve {
namespace {

StatusOr<std::string> ReadPem(const std::string& path, const char* what) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return NotFoundError(std::string("cannot read the ") + what + " " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  if (ss.str().find("-----BEGIN") == std::string::npos)
    return InvalidArgumentError(std::string("the ") + what + " " + path + " is not PEM");
  return ss.str();
}

// Plaintext, TLS, or mutual TLS, as the options say.
StatusOr<std::shared_ptr<grpc::ServerCredentials>> Credentials(const ServerOptions& o) {
  if (o.tls_cert_file.empty()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions ssl;
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  ASSIGN_OR_RETURN(pair.cert_chain, ReadPem(o.tls_cert_file, "TLS certificate"));
  ASSIGN_OR_RETURN(pair.private_key, ReadPem(o.tls_key_file, "TLS private key"));
  ssl.pem_key_cert_pairs.push_back(pair);
  if (!o.tls_client_ca_file.empty()) {
    ASSIGN_OR_RETURN(ssl.pem_root_certs, ReadPem(o.tls_client_ca_file, "TLS client CA"));
    ssl.client_certificate_request = o.tls_require_client_cert
                                         ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
                                         : GRPC_SSL_REQUEST_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(ssl);
}

}  // namespace

StatusOr<std::unique_ptr<DepthServer>> DepthServer::Create(const ServerOptions& options, EstimatorLoader loader) {
  RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<DepthServer> s(new DepthServer(options));
  s->metrics_ = std::make_unique<MetricsReporter>();
  s->metrics_->SetReady(false);
  if (options.metrics_port >= 0) {
    const std::string addr = options.metrics_host + ":" + std::to_string(options.metrics_port);
    try {
      s->exposer_ = std::make_unique<prometheus::Exposer>(addr);
    } catch (const std::exception& e) {
      return UnavailableError("cannot serve metrics on " + addr + ": " + e.what());
    }
    s->exposer_->RegisterCollectable(s->metrics_->registry());
    auto ports = s->exposer_->GetListeningPorts();
    s->metrics_port_ = ports.empty() ? options.metrics_port : ports.front();
  }
  ModelManagerOptions mo;
  mo.model_dir = options.model_dir;
  mo.warmup_runs = options.warmup_runs;
  mo.estimator = options.estimator;
  s->models_ = std::make_unique<ModelManager>(mo, std::move(loader), s->metrics_.get());
  ASSIGN_OR_RETURN(s->batcher_, Batcher::Create(options.batching, s->metrics_.get()));
  s->engine_ = std::make_unique<DepthEngine>(s->models_.get(), s->batcher_.get());
  std::string token;
  if (!options.auth_token_file.empty()) {
    std::ifstream f(options.auth_token_file);
    if (!f) return NotFoundError("cannot read the auth token file " + options.auth_token_file);
    std::stringstream ss;
    ss << f.rdbuf();
    token = ss.str();
    const auto first = token.find_first_not_of(" \t\r\n");
    const auto last = token.find_last_not_of(" \t\r\n");
    token = first == std::string::npos ? "" : token.substr(first, last - first + 1);
    if (token.empty()) return InvalidArgumentError("the auth token file " + options.auth_token_file + " is empty");
  }
  DepthServer* raw = s.get();
  ASSIGN_OR_RETURN(s->probe_, LiveProbe::Create(options.probe, s->engine_.get(), s->metrics_.get(),
                                                [raw] { return raw->ready_.load(); }));
  s->service_ = std::make_unique<DepthServiceImpl>(options, token, s->engine_.get(), s->models_.get(),
                                                   s->metrics_.get(), s->probe_.get());
  ASSIGN_OR_RETURN(std::shared_ptr<grpc::ServerCredentials> creds, Credentials(options));

  grpc::EnableDefaultHealthCheckService(true);
  // gRPC's built-in health service does not register grpc.health.v1's descriptors, so
  // reflection would list a service it cannot describe and generic tools (buf curl, grpcurl)
  // give up on the whole server. Referencing the generated descriptor links health.pb.o out
  // of scat_proto and registers it in the generated pool reflection reads.
  (void)grpc::health::v1::HealthCheckRequest::descriptor();
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  const std::string addr = options.host + ":" + std::to_string(options.port);
  builder.AddListeningPort(addr, creds, &s->port_);
  builder.RegisterService(s->service_.get());
  builder.SetMaxReceiveMessageSize(static_cast<int>(options.max_message_bytes));
  builder.SetMaxSendMessageSize(static_cast<int>(options.max_message_bytes));
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, options.max_concurrent_streams);
  if (options.max_connection_age_seconds > 0) {
    auto ms = [](double s) { return static_cast<int>(std::min(s * 1000.0, 2147483647.0)); };
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS, std::max(1, ms(options.max_connection_age_seconds)));
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS, ms(options.drain_grace_seconds));
  }
  s->server_ = builder.BuildAndStart();
  if (!s->server_ || s->port_ == 0) return UnavailableError("cannot serve gRPC on " + addr);
  s->SetReady(false);
  const char* transport = options.tls_cert_file.empty()            ? "plaintext"
                          : options.tls_client_ca_file.empty()       ? "tls"
                          : options.tls_require_client_cert ? "mtls_required"
                                                                     : "mtls_optional";
  spdlog::info("event=listening address={}:{} metrics={} transport={} auth={}", options.host, s->port_,
               s->metrics_port_ >= 0 ? "http://" + options.metrics_host + ":" + std::to_string(s->metrics_port_) +
                                           "/metrics"
                                     : std::string("off"),
               transport, token.empty() ? "none" : options.auth_scope);
  return s;
}

DepthServer::~DepthServer() { Shutdown(); }

void DepthServer::SetReady(bool ready) {
  auto* health = server_->GetHealthCheckService();
  if (health) {
    health->SetServingStatus("", true);
    health->SetServingStatus(kReadinessService, ready);
  }
  service_->SetReady(ready);
  metrics_->SetReady(ready);
  ready_ = ready;
}

Status DepthServer::LoadInitialModel() {
  auto r = models_->Load(options_.model_path);
  if (!r.ok()) return r.status();
  SetReady(true);
  spdlog::info("event=ready model={} version={}", r->current.model_id, r->current.version);
  if (options_.watch_interval_seconds > 0 && !watcher_) {
    watcher_ = std::make_unique<ModelWatcher>(models_.get(), options_.watch_interval_seconds);
    spdlog::info("event=watch_on path={} interval_s={}", r->current.model_id, options_.watch_interval_seconds);
  }
  return Status::Ok();
}

void DepthServer::BeginDrain() {
  service_->SetDraining();
  SetReady(false);
  spdlog::info("event=draining ready=false");
}

void DepthServer::Shutdown() {
  std::lock_guard<std::mutex> lock(shutdown_mu_);
  if (shut_down_) return;
  shut_down_ = true;
  if (watcher_) watcher_->Stop();
  if (!server_) {  // Create() failed half-way
    if (probe_) probe_->Stop();
    if (batcher_) batcher_->Stop();
    return;
  }
  service_->SetDraining();
  SetReady(false);
  probe_->RequestStop();
  const auto grace = std::chrono::milliseconds(static_cast<int64_t>(1000 * options_.drain_grace_seconds));
  server_->Shutdown(std::chrono::system_clock::now() + grace);
  batcher_->Stop();  // answers the probe's queued frames too, so its thread ends at once
  probe_->Stop();
  spdlog::info("event=stopped");
}

void DepthServer::Wait() {
  if (server_) server_->Wait();
}

}  // namespace scat::serve
