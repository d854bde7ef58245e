#include "clients/cpp/depth_client.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace scat::client {

const char* StatusCodeName(grpc::StatusCode code) {
  static const char* const kNames[] = {"OK",
                                       "CANCELLED",
                                       "UNKNOWN",
                                       "INVALID_ARGUMENT",
                                       "DEADLINE_EXCEEDED",
                                       "NOT_FOUND",
                                       "ALREADY_EXISTS",
                                       "PERMISSION_DENIED",
                                       "RESOURCE_EXHAUSTED",
                                       "FAILED_PRECONDITION",
                                       "ABORTED",
                                       "OUT_OF_RANGE",
                                       "UNIMPLEMENTED",
                                       "INTERNAL",
                                       "UNAVAILABLE",
                                       "DATA_LOSS",
                                       "UNAUTHENTICATED"};
  const int c = static_cast<int>(code);
  return c >= 0 && c <= 16 ? kNames[c] : "UNKNOWN";
}

std::string Describe(const grpc::Status& status) {
  if (status.ok()) return "OK";
  return std::string(StatusCodeName(status.error_code())) + ": " + status.error_message();
}

DepthClient::DepthClient(const ClientOptions& options) : options_(options) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options.max_message_bytes);
  args.SetMaxSendMessageSize(options.max_message_bytes);
  if (!options.load_balancing.empty()) args.SetLoadBalancingPolicyName(options.load_balancing);
  std::shared_ptr<grpc::ChannelCredentials> creds = grpc::InsecureChannelCredentials();
  if (options.use_tls || !options.tls_ca_pem.empty() || !options.tls_cert_pem.empty()) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = options.tls_ca_pem;
    ssl.pem_cert_chain = options.tls_cert_pem;
    ssl.pem_private_key = options.tls_key_pem;
    creds = grpc::SslCredentials(ssl);
    if (!options.tls_server_name.empty()) args.SetSslTargetNameOverride(options.tls_server_name);
  }
  channel_ = grpc::CreateCustomChannel(options.server, creds, args);
  stub_ = pb::DepthService::NewStub(channel_);
  health_ = grpc::health::v1::Health::NewStub(channel_);
}

std::unique_ptr<grpc::ClientContext> DepthClient::NewContext() const {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<int64_t>(1000 * options_.timeout_seconds)));
  if (!options_.bearer_token.empty()) ctx->AddMetadata("authorization", "Bearer " + options_.bearer_token);
  return ctx;
}

grpc::Status DepthClient::Estimate(const pb::EstimateRequest& request, pb::EstimateResponse* response) const {
  auto ctx = NewContext();
  return stub_->Estimate(ctx.get(), request, response);
}

grpc::Status DepthClient::StressTest(const pb::StressTestRequest& request,
                                     const std::function<void(const pb::StressProgress&)>& on_progress,
                                     pb::StressReport* report) const {
  auto ctx = NewContext();
  auto reader = stub_->StressTest(ctx.get(), request);
  pb::StressTestResponse msg;
  bool have_report = false;
  while (reader->Read(&msg)) {
    if (msg.has_progress() && on_progress) on_progress(msg.progress());
    if (msg.has_report()) {
      *report = msg.report();
      have_report = true;
    }
  }
  grpc::Status s = reader->Finish();
  if (s.ok() && !have_report) return grpc::Status(grpc::StatusCode::INTERNAL, "stream ended without a report");
  return s;
}

grpc::Status DepthClient::GetModelMetadata(pb::GetModelMetadataResponse* response) const {
  auto ctx = NewContext();
  return stub_->GetModelMetadata(ctx.get(), pb::GetModelMetadataRequest(), response);
}

grpc::Status DepthClient::ReloadModel(const std::string& checkpoint, pb::ReloadModelResponse* response) const {
  auto ctx = NewContext();
  pb::ReloadModelRequest req;
  req.set_checkpoint(checkpoint);
  return stub_->ReloadModel(ctx.get(), req, response);
}

grpc::Status DepthClient::GetProbeResults(pb::GetProbeResultsResponse* response) const {
  auto ctx = NewContext();
  return stub_->GetProbeResults(ctx.get(), pb::GetProbeResultsRequest(), response);
}

grpc::Status DepthClient::HealthCheck(const std::string& service,
                                      grpc::health::v1::HealthCheckResponse::ServingStatus* status) const {
  auto ctx = NewContext();
  grpc::health::v1::HealthCheckRequest req;
  req.set_service(service);
  grpc::health::v1::HealthCheckResponse resp;
  grpc::Status s = health_->Check(ctx.get(), req, &resp);
  *status = s.ok() ? resp.status() : grpc::health::v1::HealthCheckResponse::UNKNOWN;
  return s;
}

bool LoadTlsFiles(const std::string& ca_path, const std::string& cert_path, const std::string& key_path,
                  ClientOptions* options, std::string* error) {
  if (cert_path.empty() != key_path.empty()) {
    *error = "--tls-cert and --tls-key go together";
    return false;
  }
  const std::pair<const std::string*, std::string*> files[] = {
      {&ca_path, &options->tls_ca_pem}, {&cert_path, &options->tls_cert_pem}, {&key_path, &options->tls_key_pem}};
  for (const auto& [path, pem] : files) {
    if (path->empty()) continue;
    if (!ReadFileBytes(*path, pem)) {
      *error = "cannot read " + *path;
      return false;
    }
    options->use_tls = true;
  }
  return true;
}

bool ReadFileBytes(const std::string& path, std::string* bytes) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::ostringstream ss;
  ss << f.rdbuf();
  *bytes = ss.str();
  return static_cast<bool>(f) || f.eof();
}

bool WriteFileAtomic(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) return false;
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!f) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

std::string EncodeNpyFloat32(const std::string& raw_float32, uint32_t height, uint32_t width) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(height) + ", " +
                       std::to_string(width) + "), }";
  // Magic (6) + version (2) + header length (2) + header + '\n' is a multiple of 64.
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>((header.size() >> 8) & 0xff);
  out += header;
  out += raw_float32;
  return out;
}

}  // namespace scat::client
