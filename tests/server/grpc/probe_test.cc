// The live robustness probe: GetProbeResults before and after a run, the probe's report
// equal to the StressTest RPC's for the same frame (one code path), averaging over canary
// frames, the gauges, the low-mRR warning, and a canary folder without images.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>

#include "server/probe/live_probe.h"
#include "tests/server/server_test_util.h"

namespace scat::serve {
namespace {

using namespace testing;
namespace fs = std::filesystem;

// Disparity 0.1 + 0.8 x the red channel: corruptions change the prediction, pixel by pixel.
class RedChannelModel : public DepthModel {
 public:
  RedChannelModel() {
    meta_.architecture.width = 128;
    meta_.architecture.height = 64;
    meta_.training_mode = "fake";
    meta_.weights_sha256 = "bedbedbedbedbed0";
  }
  StatusOr<torch::Tensor> Predict(const torch::Tensor& images) const override {
    return (0.1 + 0.8 * images.narrow(1, 0, 1)).contiguous();
  }
  const CheckpointMetadata& metadata() const override { return meta_; }
  torch::Device device() const override { return torch::kCPU; }

 private:
  CheckpointMetadata meta_;
};

EstimatorLoader RedLoader() {
  auto model = std::make_shared<RedChannelModel>();
  return [model](const std::string&) -> StatusOr<std::shared_ptr<const DepthEstimator>> {
    return std::shared_ptr<const DepthEstimator>(DepthEstimator::Create(model).value());
  };
}

// A textured frame (gradients + noise), so that blur and noise change it.
std::string WriteCanary(const fs::path& path, int seed) {
  cv::Mat img(96, 160, CV_8UC3);
  cv::RNG rng(seed);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(rng.uniform(0, 60) + x),
                                          static_cast<uint8_t>(y * 2), static_cast<uint8_t>((x * y) % 255));
  EXPECT_TRUE(cv::imwrite(path.string(), img));
  std::vector<uchar> png;
  cv::imencode(".png", img, png);
  return std::string(png.begin(), png.end());
}

grpc::Status GetProbe(pb::DepthService::Stub& stub, pb::GetProbeResultsResponse* resp) {
  auto ctx = Ctx();
  return stub.GetProbeResults(ctx.get(), pb::GetProbeResultsRequest(), resp);
}

class ProbeTest : public ::testing::Test {
 protected:
  void Start(const ProbeOptions& probe) {
    ServerOptions o = TestOptions();
    o.probe = probe;
    o.batching.probe_idle_us = 0;
    server_ = DepthServer::Create(o, RedLoader()).value();
    ASSERT_TRUE(server_->LoadInitialModel().ok());
    stub_ = pb::DepthService::NewStub(Connect(*server_));
  }
  ProbeOptions Enabled() {
    ProbeOptions p;
    p.interval_seconds = 3600;  // the first run starts once ready; no second one in a test
    p.canary_dir = tmp_ / "canaries";
    p.corruptions = {"fog", "gaussian_noise"};
    p.severities = {1, 3};
    fs::create_directories(p.canary_dir);
    return p;
  }
  // Waits for the first run's result.
  pb::GetProbeResultsResponse WaitForProbe() {
    pb::GetProbeResultsResponse resp;
    EXPECT_TRUE(Eventually([&] { return GetProbe(*stub_, &resp).ok(); }));
    return resp;
  }
  pb::StressReport StressRpc(const std::string& png) {
    pb::StressTestRequest req;
    req.mutable_image()->set_encoded(png);
    for (const char* c : {"fog", "gaussian_noise"}) req.add_corruptions(c);
    for (int s : {1, 3}) req.add_severities(s);
    auto ctx = Ctx(120);
    auto reader = stub_->StressTest(ctx.get(), req);
    pb::StressTestResponse msg;
    pb::StressReport report;
    while (reader->Read(&msg))
      if (msg.has_report()) report = msg.report();
    EXPECT_TRUE(reader->Finish().ok());
    return report;
  }
  ::scat::testing::TempDir tmp_;
  std::unique_ptr<DepthServer> server_;
  std::unique_ptr<pb::DepthService::Stub> stub_;
};

TEST_F(ProbeTest, OffByDefault) {
  Start(ProbeOptions{});
  pb::GetProbeResultsResponse resp;
  grpc::Status s = GetProbe(*stub_, &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(s.error_message(), "the live robustness probe is off (probe.interval_seconds = 0)");
  EXPECT_EQ(MetricValue(server_->metrics().Text(), "scat_probe_last_success_timestamp_seconds"), 0);
}

TEST_F(ProbeTest, WithoutCanaryFolderItIsSkipped) {
  ProbeOptions p;
  p.interval_seconds = 10;
  Start(p);
  pb::GetProbeResultsResponse resp;
  grpc::Status s = GetProbe(*stub_, &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(s.error_message(),
            "the live robustness probe is skipped: no canary frames configured (probe.canary_dir)");
}

TEST_F(ProbeTest, AFolderWithoutImagesFailsTheRunWithAClearMessage) {
  ProbeOptions p = Enabled();
  std::ofstream(fs::path(p.canary_dir) / "notes.txt") << "no frames here";
  Start(p);
  ASSERT_TRUE(Eventually([&] {
    return MetricValue(server_->metrics().Text(), "scat_probe_runs_total{result=\"FAILED_PRECONDITION\"}") == 1;
  }));
  pb::GetProbeResultsResponse resp;
  grpc::Status s = GetProbe(*stub_, &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(s.error_message(), "no live robustness probe has finished yet; the last attempt failed: "
                               "FAILED_PRECONDITION: no canary images (.png, .jpg) in " +
                                   p.canary_dir);
}

TEST_F(ProbeTest, ReportEqualsTheStressTestOfTheSameFrameAndFeedsTheGauges) {
  ProbeOptions p = Enabled();
  const std::string png = WriteCanary(fs::path(p.canary_dir) / "a.png", 1);
  Start(p);
  const pb::GetProbeResultsResponse probe = WaitForProbe();
  EXPECT_TRUE(probe.available());
  EXPECT_EQ(probe.run(), 1u);
  EXPECT_EQ(probe.canary_frames(), 1u);
  EXPECT_EQ(probe.finished_at().size(), 20u);  // 2026-12-18T07:10:00Z
  const pb::StressReport& r = probe.report();
  EXPECT_EQ(r.reference(), "clean_prediction");
  EXPECT_EQ(r.model().model_id(), "fake.ckpt");
  ASSERT_EQ(r.cases_size(), 4);
  ASSERT_EQ(r.corruptions_size(), 2);
  EXPECT_EQ(r.corruptions(0).corruption(), "fog");
  EXPECT_LT(r.mrr(), 100);  // the corruptions changed this model's prediction
  EXPECT_GT(r.mrr(), 0);

  const pb::StressReport rpc = StressRpc(png);
  EXPECT_DOUBLE_EQ(r.mrr(), rpc.mrr());
  EXPECT_DOUBLE_EQ(r.mce(), rpc.mce());
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(r.cases(i).vs_clean().abs_rel(), rpc.cases(i).vs_clean().abs_rel());
  for (int i = 0; i < 2; ++i) EXPECT_DOUBLE_EQ(r.corruptions(i).rr(), rpc.corruptions(i).rr());

  const std::string text = server_->metrics().Text();
  EXPECT_NEAR(MetricValue(text, "scat_probe_mrr_ratio"), r.mrr() / 100, 1e-9);
  EXPECT_NEAR(MetricValue(text, "scat_probe_mce_ratio"), r.mce() / 100, 1e-9);
  EXPECT_NEAR(MetricValue(text, "scat_probe_rr_ratio{corruption=\"fog\"}"), r.corruptions(0).rr(), 1e-9);
  EXPECT_NEAR(MetricValue(text, "scat_probe_ce_ratio{corruption=\"gaussian_noise\"}"), r.corruptions(1).ce(), 1e-9);
  EXPECT_EQ(MetricValue(text, "scat_probe_runs_total{result=\"OK\"}"), 1);
  EXPECT_EQ(MetricValue(text, "scat_probe_canary_frames"), 1);
  EXPECT_GT(MetricValue(text, "scat_probe_last_success_timestamp_seconds"), 1.7e9);
  EXPECT_EQ(MetricValue(text, "scat_queue_depth{priority=\"probe\"}"), 0);
}

TEST_F(ProbeTest, CasesAreAveragedOverCanaryFrames) {
  ProbeOptions p = Enabled();
  const std::string a = WriteCanary(fs::path(p.canary_dir) / "a.png", 1);
  const std::string b = WriteCanary(fs::path(p.canary_dir) / "b.png", 2);
  Start(p);
  const pb::GetProbeResultsResponse probe = WaitForProbe();
  EXPECT_EQ(probe.canary_frames(), 2u);
  const pb::StressReport ra = StressRpc(a), rb = StressRpc(b);
  const pb::StressReport& r = probe.report();
  ASSERT_EQ(r.cases_size(), 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(r.cases(i).vs_clean().abs_rel(),
                (ra.cases(i).vs_clean().abs_rel() + rb.cases(i).vs_clean().abs_rel()) / 2, 1e-12);
    EXPECT_NEAR(r.cases(i).vs_clean().a1(), (ra.cases(i).vs_clean().a1() + rb.cases(i).vs_clean().a1()) / 2, 1e-12);
  }
}

TEST_F(ProbeTest, LowMrrIsLoggedAsAWarning) {
  auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(200);
  spdlog::default_logger()->sinks().push_back(sink);
  ProbeOptions p = Enabled();
  p.min_mrr = 100.5;  // above any mRR
  WriteCanary(fs::path(p.canary_dir) / "a.png", 1);
  Start(p);
  const pb::GetProbeResultsResponse probe = WaitForProbe();
  server_->Shutdown();
  spdlog::default_logger()->sinks().pop_back();
  std::string warning;
  for (const auto& line : sink->last_formatted())
    if (line.find("event=probe_mrr_low") != std::string::npos) warning = line;
  ASSERT_FALSE(warning.empty());
  EXPECT_NE(warning.find("[warning]"), std::string::npos) << warning;
  char expected[64];
  std::snprintf(expected, sizeof expected, "mrr=%.2f threshold=100.50", probe.report().mrr());
  EXPECT_NE(warning.find(expected), std::string::npos) << warning;
}

TEST(ProbeOptions, BadOptionsAreRefused) {
  ProbeOptions p;
  p.corruptions = {"smog"};
  Status s = p.Validate();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message().rfind("probe: unknown corruption 'smog'", 0), 0u) << s.message();
  p.corruptions = {"fog"};
  p.severities = {0};
  EXPECT_EQ(p.Validate().message(), "probe: severity 0 is outside 1-5");
  p.severities = {1};
  p.interval_seconds = -1;
  EXPECT_EQ(p.Validate().message(), "probe.interval_seconds must not be negative");
}

}  // namespace
}  // namespace scat::serve
