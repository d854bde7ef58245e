// TLS and mutual TLS with a CA and certificates made at test time by the `openssl` command:
// a TLS client is served, a plaintext client is refused; with a required client
// certificate, a client without one (or with one from another CA) is refused; scat-client and
// the Python client speak TLS with their --tls-* flags; no private key reaches a log; bad TLS
// options are refused.
#include <fcntl.h>
#include <grpc/support/log.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/test_util.h"
#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using namespace testing;
namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// CA `ca` (ca.pem/ca.key) and a certificate `name` (name.pem/name.key) signed by it.
class Pki {
 public:
  explicit Pki(const fs::path& dir) : dir_(dir) {}
  bool MakeCa(const std::string& ca) {
    return Run("openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 1 -subj /CN=" + ca +
               " -keyout " + P(ca + ".key") + " -out " + P(ca + ".pem"));
  }
  bool MakeCert(const std::string& ca, const std::string& name, const std::string& ext) {
    std::ofstream(dir_ / (name + ".ext")) << ext << "\n";
    return Run("openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -subj /CN=" + name + " -keyout " +
               P(name + ".key") + " -out " + P(name + ".csr")) &&
           Run("openssl x509 -req -days 1 -in " + P(name + ".csr") + " -CA " + P(ca + ".pem") + " -CAkey " +
               P(ca + ".key") + " -CAcreateserial -extfile " + P(name + ".ext") + " -out " + P(name + ".pem"));
  }
  std::string P(const std::string& f) const { return (dir_ / f).string(); }
  std::string Pem(const std::string& f) const { return Read(dir_ / f); }
  const std::string& log() const { return log_; }

 private:
  bool Run(const std::string& cmd) {
    scat::testing::ProcResult o = scat::testing::Exec(cmd);
    log_ += cmd + "\n" + o.output;
    return o.code == 0;
  }
  fs::path dir_;
  std::string log_;
};

class TlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (scat::testing::Exec("command -v openssl").code != 0) GTEST_SKIP() << "no openssl command";
    pki_ = std::make_unique<Pki>(tmp_.path());
    ASSERT_TRUE(pki_->MakeCa("ca") && pki_->MakeCa("other_ca") &&
                pki_->MakeCert("ca", "server", "subjectAltName=IP:127.0.0.1,DNS:localhost") &&
                pki_->MakeCert("ca", "client", "extendedKeyUsage=clientAuth") &&
                pki_->MakeCert("other_ca", "stranger", "extendedKeyUsage=clientAuth"))
        << pki_->log();
  }
  void Start(bool mutual) {
    ServerOptions o = TestOptions();
    o.tls_cert_file = pki_->P("server.pem");
    o.tls_key_file = pki_->P("server.key");
    if (mutual) {
      o.tls_client_ca_file = pki_->P("ca.pem");
      o.tls_require_client_cert = true;
    }
    server_ = DepthServer::Create(o, FakeLoader(model_)).value();
    ASSERT_TRUE(server_->LoadInitialModel().ok());
    address_ = "127.0.0.1:" + std::to_string(server_->port());
  }
  // Estimate over a channel with `creds`.
  grpc::Status Call(const std::shared_ptr<grpc::ChannelCredentials>& creds) {
    auto stub = pb::DepthService::NewStub(grpc::CreateChannel(address_, creds));
    pb::EstimateResponse resp;
    auto ctx = Ctx(10);
    return stub->Estimate(ctx.get(), RawRequest(128, 64), &resp);
  }
  std::shared_ptr<grpc::ChannelCredentials> Tls(const std::string& client = "") {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = pki_->Pem("ca.pem");
    if (!client.empty()) {
      ssl.pem_cert_chain = pki_->Pem(client + ".pem");
      ssl.pem_private_key = pki_->Pem(client + ".key");
    }
    return grpc::SslCredentials(ssl);
  }
  std::string Bin() const {
    const char* d = std::getenv("SCAT_BIN_DIR");
    return d ? d : "build/bin";
  }

  ::scat::testing::TempDir tmp_;
  std::unique_ptr<Pki> pki_;
  std::shared_ptr<FakeDepthModel> model_ = std::make_shared<FakeDepthModel>();
  std::unique_ptr<DepthServer> server_;
  std::string address_;
};

TEST_F(TlsTest, TlsClientIsServedAndPlaintextIsRefused) {
  Start(false);
  grpc::Status s = Call(Tls());
  EXPECT_TRUE(s.ok()) << s.error_message();
  s = Call(grpc::InsecureChannelCredentials());
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE) << s.error_message();
  // A client that trusts another CA refuses the server.
  grpc::SslCredentialsOptions other;
  other.pem_root_certs = pki_->Pem("other_ca.pem");
  EXPECT_EQ(Call(grpc::SslCredentials(other)).error_code(), grpc::StatusCode::UNAVAILABLE);
  const std::string text = server_->metrics().Text();
  EXPECT_EQ(MetricValue(text, "scat_requests_total{code=\"OK\",method=\"Estimate\"}"), 1);
}

TEST_F(TlsTest, MutualTlsRefusesClientsWithoutAValidCertificate) {
  Start(true);
  EXPECT_EQ(Call(Tls()).error_code(), grpc::StatusCode::UNAVAILABLE);              // no certificate
  EXPECT_EQ(Call(Tls("stranger")).error_code(), grpc::StatusCode::UNAVAILABLE);    // another CA's
  EXPECT_EQ(Call(grpc::InsecureChannelCredentials()).error_code(), grpc::StatusCode::UNAVAILABLE);
  grpc::Status s = Call(Tls("client"));
  EXPECT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(MetricValue(server_->metrics().Text(), "scat_requests_total{code=\"OK\",method=\"Estimate\"}"), 1);
}

// No private key (the server's, a client's, a stranger's) reaches a log at any level: the
// server's own log at trace level and everything written to stderr (gRPC's log at debug
// verbosity among it) while the server starts, serves and refuses clients, and stops.
TEST_F(TlsTest, NoPrivateKeyIsLoggedAtAnyLevel) {
  CapturedLog log;
  const fs::path err_path = fs::path(tmp_.path()) / "stderr.txt";
  std::fflush(stderr);
  const int saved_err = ::dup(2);
  const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  ASSERT_GE(err_fd, 0);
  ::dup2(err_fd, 2);
  gpr_set_log_verbosity(GPR_LOG_SEVERITY_DEBUG);
  Start(true);
  const grpc::Status good = Call(Tls("client"));
  const grpc::Status stranger = Call(Tls("stranger"));
  const grpc::Status none = Call(Tls());
  const grpc::Status plain = Call(grpc::InsecureChannelCredentials());
  server_->Shutdown();
  server_.reset();
  gpr_set_log_verbosity(GPR_LOG_SEVERITY_ERROR);
  std::fflush(stderr);
  ::dup2(saved_err, 2);
  ::close(saved_err);
  ::close(err_fd);
  const std::string server_log = log.Stop();
  EXPECT_TRUE(good.ok()) << good.error_message();
  EXPECT_EQ(stranger.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(none.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(plain.error_code(), grpc::StatusCode::UNAVAILABLE);
  const std::string text = server_log + Read(err_path);
  EXPECT_NE(server_log.find("event="), std::string::npos);  // the server did log
  std::printf("captured: %zu bytes of server log, %zu of stderr\n", server_log.size(), Read(err_path).size());
  EXPECT_EQ(text.find("PRIVATE KEY"), std::string::npos) << text;
  // Every base64 line of every private key, and every 24-character piece of it.
  int pieces = 0;
  for (const std::string key : {"server.key", "client.key", "stranger.key", "ca.key"}) {
    std::istringstream pem(pki_->Pem(key));
    for (std::string line; std::getline(pem, line);) {
      if (line.empty() || line.rfind("-----", 0) == 0) continue;
      for (size_t at = 0; at + 24 <= line.size(); at += 12, ++pieces)
        EXPECT_EQ(text.find(line.substr(at, 24)), std::string::npos) << key << " piece logged";
    }
  }
  EXPECT_GT(pieces, 20);
}

TEST_F(TlsTest, ClientsSpeakMutualTlsWithTheirFlags) {
  Start(true);
  const std::string tls = " --tls-ca " + pki_->P("ca.pem") + " --tls-cert " + pki_->P("client.pem") +
                          " --tls-key " + pki_->P("client.key");
  if (fs::exists(Bin() + "/scat-client")) {
    scat::testing::ProcResult ok = scat::testing::Exec(Bin() + "/scat-client health --server " + address_ + tls);
    EXPECT_EQ(ok.code, 0) << ok.output;
    EXPECT_NE(ok.output.find("ready: SERVING"), std::string::npos) << ok.output;
    scat::testing::ProcResult no_cert = scat::testing::Exec(Bin() + "/scat-client health --server " + address_ + " --tls-ca " + pki_->P("ca.pem"));
    EXPECT_EQ(no_cert.code, 1) << no_cert.output;
    EXPECT_NE(no_cert.output.find("UNAVAILABLE"), std::string::npos) << no_cert.output;
    scat::testing::ProcResult half = scat::testing::Exec(Bin() + "/scat-client health --server " + address_ + " --tls-cert " + pki_->P("client.pem"));
    EXPECT_EQ(half.code, 2) << half.output;
    EXPECT_NE(half.output.find("--tls-cert and --tls-key go together"), std::string::npos) << half.output;
  } else {
    ADD_FAILURE() << Bin() << "/scat-client is not built";
  }
  const std::string stubs = fs::path(Bin()).parent_path().string() + "/python";
  if (fs::exists(stubs + "/scatdepth/v1/depth_service_pb2.py")) {
    const std::string py = "PYTHONPATH=clients/python SCAT_PYTHON_STUBS=" + stubs +
                           " /usr/bin/python3 -m scatdepth_client --timeout 10 --server " + address_;
    scat::testing::ProcResult ok = scat::testing::Exec(py + tls + " health");
    EXPECT_EQ(ok.code, 0) << ok.output;
    EXPECT_NE(ok.output.find("ready"), std::string::npos) << ok.output;
    scat::testing::ProcResult no_cert = scat::testing::Exec(py + " --tls-ca " + pki_->P("ca.pem") + " health");
    EXPECT_EQ(no_cert.code, 1) << no_cert.output;
    EXPECT_NE(no_cert.output.find("UNAVAILABLE"), std::string::npos) << no_cert.output;
  } else {
    ADD_FAILURE() << "no generated Python stubs in " << stubs;
  }
}

TEST(TlsOptions, BadTlsOptionsAreRefused) {
  ServerOptions o = TestOptions();
  o.tls_cert_file = "server.pem";
  EXPECT_EQ(o.Validate().message(), "tls_cert_file and tls_key_file go together (both or neither)");
  o.tls_cert_file.clear();
  o.tls_client_ca_file = "ca.pem";
  EXPECT_EQ(o.Validate().message(), "tls_client_ca_file needs TLS (tls_cert_file and tls_key_file)");
  o.tls_client_ca_file.clear();
  o.tls_require_client_cert = true;
  EXPECT_EQ(o.Validate().message(), "tls_require_client_cert needs tls_client_ca_file");
  o.tls_require_client_cert = false;
  o.tls_cert_file = "/nonexistent/server.pem";
  o.tls_key_file = "/nonexistent/server.key";
  auto s = DepthServer::Create(o, FakeLoader(std::make_shared<FakeDepthModel>()));
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(s.status().message(), "cannot read the TLS certificate /nonexistent/server.pem");
}

}  // namespace
}  // namespace scat::serve
