// Health transitions, hot reload (a bad checkpoint refused while the old model serves, a good
// one swapped in under load with no failed request), and metric values over real HTTP.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using namespace testing;
using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;

HealthCheckResponse::ServingStatus Health(grpc::health::v1::Health::Stub& stub, const std::string& service) {
  HealthCheckRequest req;
  req.set_service(service);
  HealthCheckResponse resp;
  auto ctx = Ctx();
  grpc::Status s = stub.Check(ctx.get(), req, &resp);
  EXPECT_TRUE(s.ok()) << s.error_message();
  return resp.status();
}

grpc::Status Estimate(pb::DepthService::Stub& stub, pb::EstimateResponse* resp = nullptr) {
  pb::EstimateResponse local;
  auto ctx = Ctx();
  return stub.Estimate(ctx.get(), RawRequest(128, 64), resp ? resp : &local);
}

TEST(Health, NotReadyUntilLoadedAndAgainWhenDraining) {
  auto model = std::make_shared<FakeDepthModel>();
  auto server = DepthServer::Create(TestOptions(), FakeLoader(model)).value();
  auto channel = Connect(*server);
  auto health = grpc::health::v1::Health::NewStub(channel);
  auto stub = pb::DepthService::NewStub(channel);

  EXPECT_EQ(Health(*health, ""), HealthCheckResponse::SERVING);
  EXPECT_EQ(Health(*health, kReadinessService), HealthCheckResponse::NOT_SERVING);
  grpc::Status s = Estimate(*stub);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(s.error_message(), "server is not ready (model loading or warming up)");
  EXPECT_EQ(MetricValue(server->metrics().Text(), "scat_server_ready"), 0);

  ASSERT_TRUE(server->LoadInitialModel().ok());
  EXPECT_EQ(Health(*health, kReadinessService), HealthCheckResponse::SERVING);
  EXPECT_TRUE(Estimate(*stub).ok());
  {
    pb::ServerReadyResponse r;
    auto ctx = Ctx();
    ASSERT_TRUE(stub->ServerReady(ctx.get(), pb::ServerReadyRequest(), &r).ok());
    EXPECT_TRUE(r.ready());
  }
  EXPECT_EQ(MetricValue(server->metrics().Text(), "scat_server_ready"), 1);

  server->BeginDrain();
  EXPECT_EQ(Health(*health, kReadinessService), HealthCheckResponse::NOT_SERVING);
  EXPECT_EQ(Health(*health, ""), HealthCheckResponse::SERVING);
  s = Estimate(*stub);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(s.error_message(), "server is draining (shutting down); send frames elsewhere");
  server->Shutdown();
}

class ReloadTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(tmp_ / "models");
    std::filesystem::create_directories(tmp_ / "other");
    WriteTinyCheckpoint(tmp_ / "models/a.ckpt", 1);
    WriteTinyCheckpoint(tmp_ / "models/b.ckpt", 2);
    WriteTinyCheckpoint(tmp_ / "other/x.ckpt", 3);
    // A truncated copy of a.ckpt.
    std::ifstream in(tmp_ / "models/a.ckpt", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(tmp_ / "models/bad.ckpt", std::ios::binary).write(bytes.data(), bytes.size() / 2);
    ServerOptions o = TestOptions(tmp_ / "models/a.ckpt");
    server_ = DepthServer::Create(o).value();
    ASSERT_TRUE(server_->LoadInitialModel().ok());
    stub_ = pb::DepthService::NewStub(Connect(*server_));
  }
  std::string Version() {
    pb::ModelReadyResponse r;
    auto ctx = Ctx();
    EXPECT_TRUE(stub_->ModelReady(ctx.get(), pb::ModelReadyRequest(), &r).ok());
    EXPECT_TRUE(r.ready());
    return r.model().version();
  }
  grpc::Status Reload(const std::string& name, pb::ReloadModelResponse* resp) {
    pb::ReloadModelRequest req;
    req.set_checkpoint(name);
    auto ctx = Ctx(60);
    return stub_->ReloadModel(ctx.get(), req, resp);
  }
  ::scat::testing::TempDir tmp_;
  std::unique_ptr<DepthServer> server_;
  std::unique_ptr<pb::DepthService::Stub> stub_;
};

TEST_F(ReloadTest, BadCheckpointIsRefusedAndTheOldModelKeepsServing) {
  const std::string before = Version();
  pb::ReloadModelResponse resp;
  grpc::Status s = Reload("bad.ckpt", &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::DATA_LOSS) << s.error_message();
  EXPECT_NE(s.error_message().find("cannot load"), std::string::npos) << s.error_message();
  EXPECT_NE(s.error_message().find("bad.ckpt"), std::string::npos) << s.error_message();
  EXPECT_EQ(Version(), before);
  pb::EstimateResponse est;
  ASSERT_TRUE(Estimate(*stub_, &est).ok());
  EXPECT_EQ(est.model().version(), before);

  s = Reload("missing.ckpt", &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND) << s.error_message();
  s = Reload("../other/x.ckpt", &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(s.error_message().find("is outside the model directory"), std::string::npos) << s.error_message();
  // A symbolic link inside the model directory that points out of it is refused the same way.
  std::filesystem::create_symlink(tmp_ / "other/x.ckpt", tmp_ / "models/link.ckpt");
  s = Reload("link.ckpt", &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::PERMISSION_DENIED) << s.error_message();
  EXPECT_NE(s.error_message().find("is outside the model directory"), std::string::npos) << s.error_message();
  EXPECT_EQ(Version(), before);
  const std::string text = server_->metrics().Text();
  EXPECT_EQ(MetricValue(text, "scat_model_reloads_total{result=\"refused\"}"), 4);
  EXPECT_EQ(MetricValue(text, "scat_model_reloads_total{result=\"ok\"}"), 0);
}

TEST_F(ReloadTest, GoodCheckpointIsSwappedInUnderLoadWithoutAFailedRequest) {
  const std::string before = Version();
  std::atomic<bool> stop{false};
  std::atomic<int> ok{0};
  std::vector<std::string> failures;
  std::thread load([&] {
    while (!stop) {
      grpc::Status s = Estimate(*stub_);
      if (s.ok()) ++ok;
      else failures.push_back(s.error_message());
    }
  });
  ASSERT_TRUE(Eventually([&] { return ok > 0; }));
  pb::ReloadModelResponse resp;
  grpc::Status s = Reload("b.ckpt", &resp);
  const int ok_at_swap = ok;
  ASSERT_TRUE(Eventually([&] { return ok > ok_at_swap + 1; }));  // served on after the swap
  stop = true;
  load.join();
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(resp.previous().version(), before);
  EXPECT_EQ(resp.current().model_id(), "b.ckpt");
  EXPECT_NE(resp.current().version(), before);
  EXPECT_EQ(Version(), resp.current().version());
  EXPECT_TRUE(failures.empty()) << failures.front();
  const std::string text = server_->metrics().Text();
  EXPECT_EQ(MetricValue(text, "scat_model_reloads_total{result=\"ok\"}"), 1);
  EXPECT_EQ(MetricValue(text, "scat_model_info{model_id=\"b.ckpt\",precision=\"fp32\",training_mode=\"init\",version=\"" +
                                  resp.current().version() + "\"}"),
            1);
  EXPECT_EQ(text.find("model_id=\"a.ckpt\""), std::string::npos);  // the old model's info series is gone
}

// server.max_connection_age_seconds: the server closes a client's connection after about that
// long (GOAWAY), so an idle channel falls back to IDLE and re-resolves on its next call, which
// succeeds; calls made across several closes all succeed. Without the option the connection
// stays open. (gRPC adds ±10 % jitter to the age; the checks poll instead of timing it.)
TEST(ConnectionAge, OldConnectionsAreClosedAndCallsKeepSucceeding) {
  auto model = std::make_shared<FakeDepthModel>();
  for (double age : {0.0, 0.3}) {
    ServerOptions o = TestOptions();
    o.max_connection_age_seconds = age;
    o.drain_grace_seconds = 1;
    auto server = DepthServer::Create(o, FakeLoader(model)).value();
    ASSERT_TRUE(server->LoadInitialModel().ok());
    auto channel = Connect(*server);
    auto stub = pb::DepthService::NewStub(channel);
    ASSERT_TRUE(Estimate(*stub).ok());
    ASSERT_EQ(channel->GetState(false), GRPC_CHANNEL_READY);
    if (age > 0) {
      EXPECT_TRUE(Eventually([&] { return channel->GetState(false) == GRPC_CHANNEL_IDLE; }))
          << "the server never closed the connection; state " << channel->GetState(false);
      for (int i = 0; i < 15; ++i) {  // about 1.5 s: across several connection lifetimes
        grpc::Status st = Estimate(*stub);
        EXPECT_TRUE(st.ok()) << "call " << i << ": " << st.error_message();
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1500));
      EXPECT_EQ(channel->GetState(false), GRPC_CHANNEL_READY) << "closed without max_connection_age_seconds";
    }
    server->Shutdown();
  }
  ServerOptions bad = TestOptions();
  bad.max_connection_age_seconds = -1;
  EXPECT_EQ(bad.Validate().message(), "max_connection_age_seconds must be in 0 - 1 year (0 = never)");
}

using scat::testing::HttpGet;

TEST(Metrics, CountsAKnownNumberOfRequestsOnTheHttpEndpoint) {
  auto model = std::make_shared<FakeDepthModel>();
  ServerOptions o = TestOptions();
  o.metrics_port = 0;
  auto server = DepthServer::Create(o, FakeLoader(model)).value();
  ASSERT_TRUE(server->LoadInitialModel().ok());
  ASSERT_GT(server->metrics_port(), 0);
  auto stub = pb::DepthService::NewStub(Connect(*server));
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(Estimate(*stub).ok());
  pb::EstimateRequest bad;
  bad.mutable_image()->set_encoded("nope");
  pb::EstimateResponse resp;
  auto ctx = Ctx();
  EXPECT_EQ(stub->Estimate(ctx.get(), bad, &resp).error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  const std::string http = HttpGet(server->metrics_port(), "/metrics");
  ASSERT_EQ(http.rfind("HTTP/1.1 200", 0), 0u) << http.substr(0, 200);
  const std::string body = http.substr(http.find("\r\n\r\n") + 4);
  EXPECT_EQ(MetricValue(body, "scat_requests_total{code=\"OK\",method=\"Estimate\"}"), 3);
  EXPECT_EQ(MetricValue(body, "scat_requests_total{code=\"INVALID_ARGUMENT\",method=\"Estimate\"}"), 1);
  EXPECT_EQ(MetricValue(body, "scat_request_duration_seconds_count{method=\"Estimate\"}"), 4);
  EXPECT_EQ(MetricValue(body, "scat_batch_size_count"), 3);
  EXPECT_EQ(MetricValue(body, "scat_batch_size_bucket{le=\"1\"}"), 3);
  EXPECT_EQ(MetricValue(body, "scat_queue_duration_seconds_count"), 3);
  EXPECT_EQ(MetricValue(body, "scat_inference_duration_seconds_count"), 3);
  EXPECT_EQ(MetricValue(body, "scat_inflight_requests"), 0);
  EXPECT_EQ(MetricValue(body, "scat_queue_depth{priority=\"live\"}"), 0);
  EXPECT_EQ(MetricValue(body, "scat_model_info{model_id=\"fake.ckpt\",precision=\"fp32\",training_mode=\"fake\",version=\"fa4efa4efa4e\"}"),
            1);
  EXPECT_NE(body.find("# TYPE scat_request_duration_seconds histogram"), std::string::npos);
}

}  // namespace
}  // namespace scat::serve
