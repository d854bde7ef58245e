// StressTest over gRPC: argument errors, progress messages, and the report's values for a
// model whose prediction no corruption can change (every RR is 1, mRR 100).
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using namespace testing;

class StressRpcTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = DepthServer::Create(TestOptions(), FakeLoader(model_)).value();
    ASSERT_TRUE(server_->LoadInitialModel().ok());
    stub_ = pb::DepthService::NewStub(Connect(*server_));
  }
  pb::StressTestRequest Request(std::vector<std::string> corruptions, std::vector<int> severities) {
    pb::StressTestRequest req;
    *req.mutable_image() = RawRequest(96, 64, 90).image();
    for (auto& c : corruptions) req.add_corruptions(c);
    for (int s : severities) req.add_severities(s);
    return req;
  }
  grpc::Status Run(const pb::StressTestRequest& req, std::vector<pb::StressTestResponse>* out) {
    auto ctx = Ctx(120);
    auto reader = stub_->StressTest(ctx.get(), req);
    pb::StressTestResponse msg;
    while (reader->Read(&msg)) out->push_back(msg);
    return reader->Finish();
  }
  std::shared_ptr<FakeDepthModel> model_ = std::make_shared<FakeDepthModel>(0.3f);
  std::unique_ptr<DepthServer> server_;
  std::unique_ptr<pb::DepthService::Stub> stub_;
};

TEST_F(StressRpcTest, UnknownCorruption) {
  std::vector<pb::StressTestResponse> out;
  grpc::Status s = Run(Request({"fog", "smog"}, {1}), &out);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message().rfind("unknown corruption 'smog'; known: brightness, dark, fog", 0), 0u)
      << s.error_message();
  EXPECT_TRUE(out.empty());
}

TEST_F(StressRpcTest, SeverityOutOfRange) {
  std::vector<pb::StressTestResponse> out;
  grpc::Status s = Run(Request({"fog"}, {1, 6}), &out);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message(), "severity 6 is outside 1-5");
}

TEST_F(StressRpcTest, ProgressThenReport) {
  std::vector<pb::StressTestResponse> out;
  ASSERT_TRUE(Run(Request({"brightness", "gaussian_noise"}, {1, 5}), &out).ok());
  ASSERT_EQ(out.size(), 5u);  // 4 progress messages + the report
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(out[i].has_progress());
    EXPECT_EQ(out[i].progress().done(), static_cast<uint32_t>(i + 1));
    EXPECT_EQ(out[i].progress().total(), 4u);
  }
  EXPECT_EQ(out[1].progress().last_case().corruption(), "brightness");
  EXPECT_EQ(out[1].progress().last_case().severity(), 5);
  ASSERT_TRUE(out[4].has_report());
  const pb::StressReport& r = out[4].report();
  EXPECT_EQ(r.reference(), "clean_prediction");
  ASSERT_EQ(r.cases_size(), 4);
  ASSERT_EQ(r.corruptions_size(), 2);
  EXPECT_EQ(r.corruptions(1).corruption(), "gaussian_noise");
  for (const auto& c : r.cases()) {
    EXPECT_NEAR(c.vs_clean().abs_rel(), 0, 1e-6);
    EXPECT_NEAR(c.vs_clean().a1(), 1, 1e-9);
    EXPECT_FALSE(c.has_ground_truth());
  }
  EXPECT_DOUBLE_EQ(r.dee_clean(), 0);
  EXPECT_NEAR(r.mrr(), 100, 1e-9);
  EXPECT_NEAR(r.corruptions(0).rr(), 1, 1e-9);
  EXPECT_EQ(r.model().model_id(), "fake.ckpt");
  // The clean frame and the 4 cases went through the batcher (plus one warm-up pass).
  EXPECT_EQ(model_->batch_sizes().size() >= 2u, true);
  EXPECT_EQ(MetricValue(server_->metrics().Text(), "scat_stress_tests_total{code=\"OK\"}"), 1);
}

TEST_F(StressRpcTest, AgainstGroundTruth) {
  pb::StressTestRequest req = Request({"contrast"}, {2});
  cv::Mat gt(64, 96, CV_16UC1, cv::Scalar(2560));  // 10 m everywhere
  std::vector<uchar> png;
  cv::imencode(".png", gt, png);
  req.set_ground_truth_png16(std::string(png.begin(), png.end()));
  std::vector<pb::StressTestResponse> out;
  ASSERT_TRUE(Run(req, &out).ok());
  const pb::StressReport& r = out.back().report();
  EXPECT_EQ(r.reference(), "ground_truth");
  ASSERT_EQ(r.cases_size(), 1);
  EXPECT_TRUE(r.cases(0).has_ground_truth());
  // A constant prediction, median-scaled onto a constant ground truth, is exact.
  EXPECT_NEAR(r.cases(0).vs_ground_truth().abs_rel(), 0, 1e-6);
  EXPECT_NEAR(r.cases(0).vs_ground_truth().a1(), 1, 1e-9);
  EXPECT_NEAR(r.mrr(), 100, 1e-9);
}

TEST_F(StressRpcTest, GroundTruthOfTheWrongSize) {
  pb::StressTestRequest req = Request({"contrast"}, {2});
  cv::Mat gt(10, 10, CV_16UC1, cv::Scalar(2560));
  std::vector<uchar> png;
  cv::imencode(".png", gt, png);
  req.set_ground_truth_png16(std::string(png.begin(), png.end()));
  std::vector<pb::StressTestResponse> out;
  grpc::Status s = Run(req, &out);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(s.error_message(), "ground truth must be a depth map at the frame's size (96x64)");
}

}  // namespace
}  // namespace scat::serve
