// A model that fails (a LibTorch error, out of memory, maps that make Postprocess throw
// inside LibTorch, the wrong number of maps) must cost one request a clean INTERNAL on every
// path that runs it (unary Estimate, EstimateStream's writer thread, StressTest, the live
// probe's thread), and the server must answer the next request normally. Before the
// estimator's stages returned Status, the stream writer and the probe let such exceptions
// reach std::terminate and took the whole server down.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using namespace testing;
namespace fs = std::filesystem;

class FaultTest : public ::testing::Test {
 protected:
  void Start(ServerOptions o = TestOptions()) {
    server_ = DepthServer::Create(o, FakeLoader(model_)).value();
    ASSERT_TRUE(server_->LoadInitialModel().ok());
    stub_ = pb::DepthService::NewStub(Connect(*server_));
  }
  grpc::Status Estimate(pb::EstimateResponse* resp) {
    auto ctx = Ctx();
    return stub_->Estimate(ctx.get(), RawRequest(64, 40), resp);
  }
  void ExpectServing() {
    pb::EstimateResponse resp;
    grpc::Status s = Estimate(&resp);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(resp.width(), 64u);
    EXPECT_EQ(resp.height(), 40u);
  }
  std::shared_ptr<FakeDepthModel> model_ = std::make_shared<FakeDepthModel>(0.4f);
  std::unique_ptr<DepthServer> server_;
  std::unique_ptr<pb::DepthService::Stub> stub_;
};

TEST_F(FaultTest, UnaryEstimateAnswersInternalForEveryFaultAndKeepsServing) {
  Start();
  const std::pair<Fault, std::string> faults[] = {{Fault::kThrow, "batching failed: injected fault"},
                                                  {Fault::kOutOfMemory, "batching failed: std::bad_alloc"},
                                                  {Fault::kEmptyMaps, "postprocessing failed"},
                                                  {Fault::kWrongBatch, "the model returned shape [2, 1, 64, 128] for 1 frames"}};
  for (const auto& [fault, message] : faults) {
    model_->SetFault(fault);
    pb::EstimateResponse resp;
    grpc::Status s = Estimate(&resp);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INTERNAL) << message;
    EXPECT_NE(s.error_message().find(message), std::string::npos) << s.error_message();
    model_->SetFault(Fault::kNone);
    ExpectServing();
  }
}

TEST_F(FaultTest, StreamReportsTheFaultInlineAndGoesOn) {
  Start();
  auto ctx = Ctx();
  auto stream = stub_->EstimateStream(ctx.get());
  pb::StreamResponse r;
  for (Fault fault : {Fault::kEmptyMaps, Fault::kThrow, Fault::kNone}) {
    model_->SetFault(fault);
    ASSERT_TRUE(stream->Write(RawRequest(48, 32)));
    ASSERT_TRUE(stream->Read(&r));
    if (fault == Fault::kNone) {
      EXPECT_EQ(r.error_code(), 0);
      EXPECT_EQ(r.response().width(), 48u);
    } else {
      EXPECT_EQ(r.error_code(), static_cast<int>(grpc::StatusCode::INTERNAL));
      EXPECT_FALSE(r.has_response());
      EXPECT_NE(r.error_message().find(fault == Fault::kEmptyMaps ? "postprocessing failed" : "injected fault"),
                std::string::npos)
          << r.error_message();
    }
  }
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
  ExpectServing();
}

TEST_F(FaultTest, StressTestEndsWithInternalAndTheServerGoesOn) {
  Start();
  model_->SetFault(Fault::kEmptyMaps);
  pb::StressTestRequest req;
  *req.mutable_image() = RawRequest(96, 64, 90).image();
  req.add_corruptions("fog");
  req.add_severities(1);
  auto ctx = Ctx(60);
  auto reader = stub_->StressTest(ctx.get(), req);
  pb::StressTestResponse msg;
  while (reader->Read(&msg)) {
  }
  grpc::Status s = reader->Finish();
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INTERNAL);
  EXPECT_NE(s.error_message().find("postprocessing failed"), std::string::npos) << s.error_message();
  model_->SetFault(Fault::kNone);
  ExpectServing();
}

TEST_F(FaultTest, ProbeRunFailsWithInternalAndTheServerGoesOn) {
  ::scat::testing::TempDir tmp;
  const fs::path canaries = fs::path(tmp.path()) / "canaries";
  fs::create_directories(canaries);
  cv::Mat frame(64, 96, CV_8UC3);
  cv::randu(frame, 0, 255);
  ASSERT_TRUE(cv::imwrite((canaries / "a.png").string(), frame));
  ServerOptions o = TestOptions();
  o.probe.interval_seconds = 3600;  // one run, once ready
  o.probe.canary_dir = canaries.string();
  o.probe.corruptions = {"fog"};
  o.probe.severities = {1};
  o.batching.probe_idle_us = 0;
  model_->SetFault(Fault::kEmptyMaps, /*from_call=*/o.warmup_runs);  // the warm-up succeeds
  Start(o);
  ASSERT_TRUE(Eventually([&] {
    return MetricValue(server_->metrics().Text(), "scat_probe_runs_total{result=\"INTERNAL\"}") == 1;
  }));
  auto ctx = Ctx();
  pb::GetProbeResultsResponse resp;
  grpc::Status s = stub_->GetProbeResults(ctx.get(), pb::GetProbeResultsRequest(), &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_NE(s.error_message().find("the last attempt failed: INTERNAL: "), std::string::npos) << s.error_message();
  EXPECT_NE(s.error_message().find("postprocessing failed"), std::string::npos) << s.error_message();
  model_->SetFault(Fault::kNone);
  ExpectServing();
}

}  // namespace
}  // namespace scat::serve
