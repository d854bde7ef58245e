// Bearer-token authentication: for every RPC, or for the admin RPC only; health stays open.
#include <gtest/gtest.h>


#include <fstream>
#include <sstream>

#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using namespace testing;

class AuthTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    std::ofstream(tmp_ / "token") << "s3cret-token\n";
    ServerOptions o = TestOptions();
    o.auth_token_file = tmp_ / "token";
    o.auth_scope = GetParam();
    server_ = DepthServer::Create(o, FakeLoader(model_)).value();
    ASSERT_TRUE(server_->LoadInitialModel().ok());
    channel_ = Connect(*server_);
    stub_ = pb::DepthService::NewStub(channel_);
  }
  grpc::Status Estimate(const std::string& authorization) {
    pb::EstimateResponse resp;
    auto ctx = Ctx();
    if (!authorization.empty()) ctx->AddMetadata("authorization", authorization);
    return stub_->Estimate(ctx.get(), RawRequest(64, 64), &resp);
  }
  grpc::Status Reload(const std::string& authorization) {
    pb::ReloadModelResponse resp;
    auto ctx = Ctx();
    if (!authorization.empty()) ctx->AddMetadata("authorization", authorization);
    return stub_->ReloadModel(ctx.get(), pb::ReloadModelRequest(), &resp);
  }
  ::scat::testing::TempDir tmp_;
  std::shared_ptr<FakeDepthModel> model_ = std::make_shared<FakeDepthModel>();
  std::unique_ptr<DepthServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<pb::DepthService::Stub> stub_;
};

TEST_P(AuthTest, TokenIsRequiredWhereConfigured) {
  const bool all = GetParam() == "all";
  grpc::Status s = Estimate("");
  if (all) {
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(s.error_message(), "missing bearer token (metadata 'authorization: Bearer <token>')");
    s = Estimate("Bearer s3cret-tokex");
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(s.error_message(), "wrong bearer token");
  } else {
    EXPECT_TRUE(s.ok()) << s.error_message();
  }
  EXPECT_TRUE(Estimate("Bearer s3cret-token").ok());

  s = Reload("");
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  s = Reload("Bearer s3cret-token");
  EXPECT_TRUE(s.ok()) << s.error_message();  // reloads fake.ckpt again through the fake loader

  // Health needs no token.
  auto health = grpc::health::v1::Health::NewStub(channel_);
  grpc::health::v1::HealthCheckRequest req;
  req.set_service(kReadinessService);
  grpc::health::v1::HealthCheckResponse resp;
  auto ctx = Ctx();
  ASSERT_TRUE(health->Check(ctx.get(), req, &resp).ok());
  EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING);

  EXPECT_EQ(MetricValue(server_->metrics().Text(), "scat_requests_total{code=\"UNAUTHENTICATED\",method=\"ReloadModel\"}"),
            1);
}

INSTANTIATE_TEST_SUITE_P(Scopes, AuthTest, ::testing::Values("all", "admin"));

// The token never reaches the log, at any level: not the configured one, not a wrong one a
// client sends, not on a refused or an accepted call, nor when the server starts and stops.
TEST(AuthLogging, NoTokenIsLoggedAtAnyLevel) {
  CapturedLog log;
  {
    ::scat::testing::TempDir tmp;
    std::ofstream(tmp / "token") << "s3cret-token\n";
    ServerOptions o = TestOptions();
    o.auth_token_file = tmp / "token";
    auto model = std::make_shared<FakeDepthModel>();
    auto server = DepthServer::Create(o, FakeLoader(model)).value();
    ASSERT_TRUE(server->LoadInitialModel().ok());
    auto stub = pb::DepthService::NewStub(Connect(*server));
    for (const std::string& auth : {std::string("Bearer s3cret-token"), std::string("Bearer wr0ng-guess"),
                                    std::string("s3cret-token"), std::string()}) {
      pb::EstimateResponse resp;
      auto ctx = Ctx();
      if (!auth.empty()) ctx->AddMetadata("authorization", auth);
      (void)stub->Estimate(ctx.get(), RawRequest(64, 64), &resp);
      pb::ReloadModelResponse r;
      auto ctx2 = Ctx();
      if (!auth.empty()) ctx2->AddMetadata("authorization", auth);
      (void)stub->ReloadModel(ctx2.get(), pb::ReloadModelRequest(), &r);
    }
    server->Shutdown();
  }
  const std::string text = log.Stop();
  EXPECT_FALSE(text.empty());  // the server did log (start, reloads, shutdown)
  EXPECT_EQ(text.find("s3cret"), std::string::npos) << text;
  EXPECT_EQ(text.find("wr0ng-guess"), std::string::npos) << text;
}



TEST(AuthOptions, MissingTokenFileAndBadScopeAreRefused) {
  ServerOptions o = TestOptions();
  o.auth_token_file = "/nonexistent/token";
  EXPECT_EQ(DepthServer::Create(o).status().code(), StatusCode::kNotFound);
  o.auth_token_file.clear();
  o.auth_scope = "some";
  EXPECT_EQ(DepthServer::Create(o).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace scat::serve
