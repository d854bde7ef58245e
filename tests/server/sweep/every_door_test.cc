// One robustness request through every door gives the same cases and numbers: scat-eval's
// EvaluateRobustness (the offline evaluator), the StressTest RPC and the live probe, on the
// same real (untrained) ResNet-18 checkpoint, the same frame and the same ground truth. The
// three share core/metrics/robustness_sweep (rules, case loop, summary); this test is what
// keeps them from drifting apart again.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

#include "core/estimator/depth_estimator.h"
#include "core/io/depth_png.h"
#include "core/io/image.h"
#include "core/kitti/layout.h"
#include "server/probe/live_probe.h"
#include "tests/server/server_test_util.h"
#include "trainer/eval/evaluator.h"
#include "trainer/eval/robustness_eval.h"

namespace scat::serve {
namespace {

using namespace testing;
namespace fs = std::filesystem;

constexpr char kFolder[] = "2000_01_01/2000_01_01_drive_0001_sync";

// A textured 128x64 frame (BGR, as OpenCV writes it) and a dense ground truth of 3-60 m,
// farther towards the top, with a band of invalid pixels.
cv::Mat Frame() {
  cv::Mat img(64, 128, CV_8UC3);
  cv::RNG rng(5);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uint8_t>(rng.uniform(0, 80) + x), static_cast<uint8_t>(3 * y),
                                          static_cast<uint8_t>((x * y) % 251));
  return img;
}
cv::Mat GroundTruth() {
  cv::Mat gt(64, 128, CV_32F);
  for (int y = 0; y < gt.rows; ++y)
    for (int x = 0; x < gt.cols; ++x) gt.at<float>(y, x) = y < 20 ? 0.f : 3.f + 57.f * (63 - y) / 43.f + 0.05f * x;
  return gt;
}

std::string Png(const cv::Mat& m) {
  std::vector<uchar> buf;
  EXPECT_TRUE(cv::imencode(".png", m, buf));
  return std::string(buf.begin(), buf.end());
}

TEST(EveryDoorTest, TheSameRequestGivesTheSameNumbersInTheEvaluatorTheStressRpcAndTheProbe) {
  ::scat::testing::TempDir tmp;
  const fs::path root = tmp.path();
  const std::string ckpt = root / "model.ckpt";
  WriteTinyCheckpoint(ckpt, 11);
  const cv::Mat bgr = Frame();
  const cv::Mat gt = GroundTruth();
  // The requests ask in an order that is not Table 1's, with severities descending.
  const std::vector<std::string> corruptions = {"gaussian_noise", "fog"};
  const std::vector<int> severities = {3, 1};

  // Door 1: the offline evaluator, on a KITTI-layout folder holding the frame.
  ASSERT_TRUE(WritePng(kitti::ImagePath((root / "data").string(), kFolder, 0), bgr).ok());
  ASSERT_TRUE(WriteDepthPng(kitti::DepthGtPath((root / "data").string(), kFolder, 0), gt).ok());
  auto estimator = DepthEstimator::Create(ckpt, DepthEstimatorOptions{});
  ASSERT_TRUE(estimator.ok()) << estimator.status();
  eval::RobustnessOptions ro;
  ro.corruptions = corruptions;
  ro.severities = severities;
  ro.corrupt_width = 0;  // corrupt the frame at its own size, as the RPC does
  ro.corrupt_height = 0;
  auto offline = eval::EvaluateRobustness(eval::EstimatorDisparity(**estimator), (root / "data").string(),
                                          {{kFolder, 0, 'l'}}, eval::EvaluationOptions{}, ro);
  ASSERT_TRUE(offline.ok()) << offline.status();

  // Doors 2 and 3: a server on the same checkpoint with the probe on a canary folder holding
  // the same frame and ground truth.
  const fs::path canaries = root / "canaries";
  fs::create_directories(canaries);
  ASSERT_TRUE(cv::imwrite((canaries / "a.png").string(), bgr));
  ASSERT_TRUE(WriteDepthPng((canaries / "a_depth.png").string(), gt).ok());
  ServerOptions o = TestOptions(ckpt);
  o.probe.interval_seconds = 3600;
  o.probe.canary_dir = canaries.string();
  o.probe.corruptions = corruptions;
  o.probe.severities = severities;
  o.batching.probe_idle_us = 0;
  auto server = DepthServer::Create(o);
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_TRUE((*server)->LoadInitialModel().ok());
  auto stub = pb::DepthService::NewStub(Connect(**server));

  pb::StressTestRequest req;
  req.mutable_image()->set_encoded(Png(bgr));
  req.set_ground_truth_png16(Png(DepthToUint16(gt).value()));
  for (const auto& c : corruptions) req.add_corruptions(c);
  for (int s : severities) req.add_severities(s);
  auto ctx = Ctx(120);
  auto reader = stub->StressTest(ctx.get(), req);
  pb::StressTestResponse msg;
  pb::StressReport rpc;
  while (reader->Read(&msg))
    if (msg.has_report()) rpc = msg.report();
  ASSERT_TRUE(reader->Finish().ok());

  pb::GetProbeResultsResponse probe;
  ASSERT_TRUE(Eventually([&] {
    auto c = Ctx();
    return stub->GetProbeResults(c.get(), pb::GetProbeResultsRequest(), &probe).ok();
  }));

  // The same cases in the same order (Table 1's corruptions, the severities as asked).
  const std::vector<std::pair<std::string, int>> want = {{"fog", 3}, {"fog", 1}, {"gaussian_noise", 3},
                                                         {"gaussian_noise", 1}};
  ASSERT_EQ(offline->cases.size(), want.size());
  for (const pb::StressReport* r : std::vector<const pb::StressReport*>{&rpc, &probe.report()}) {
    EXPECT_EQ(r->reference(), "ground_truth");
    ASSERT_EQ(r->cases_size(), static_cast<int>(want.size()));
    ASSERT_EQ(r->corruptions_size(), 2);
    for (size_t i = 0; i < want.size(); ++i) {
      SCOPED_TRACE(want[i].first + " " + std::to_string(want[i].second));
      EXPECT_EQ(offline->cases[i].corruption, want[i].first);
      EXPECT_EQ(offline->cases[i].severity, want[i].second);
      EXPECT_EQ(r->cases(i).corruption(), want[i].first);
      EXPECT_EQ(r->cases(i).severity(), want[i].second);
      ASSERT_TRUE(r->cases(i).has_ground_truth());
      // The same numbers (to float precision: the server may batch the corrupted frames).
      EXPECT_NEAR(r->cases(i).vs_ground_truth().abs_rel(), offline->cases[i].errors.abs_rel, 1e-5);
      EXPECT_NEAR(r->cases(i).vs_ground_truth().a1(), offline->cases[i].errors.a1, 1e-5);
      EXPECT_NEAR(r->cases(i).vs_ground_truth().rmse(), offline->cases[i].errors.rmse, 1e-4);
    }
    EXPECT_NEAR(r->dee_clean(), offline->summary.dee_clean, 1e-5);
    EXPECT_NEAR(r->mce(), offline->summary.mce, 1e-3);
    EXPECT_NEAR(r->mrr(), offline->summary.mrr, 1e-3);
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(r->corruptions(k).corruption(), offline->summary.corruptions[k].corruption);
      EXPECT_NEAR(r->corruptions(k).dee(), offline->summary.corruptions[k].dee, 1e-5);
    }
  }
  // Not a trivial agreement: the corruptions moved the prediction.
  EXPECT_NE(offline->cases[0].errors.abs_rel, offline->clean.abs_rel);
  EXPECT_GT(offline->summary.mce, 0);
}

}  // namespace
}  // namespace scat::serve
