// The request fuzz target (fuzz/request_fuzz.cc) replayed in the ordinary build: valid
// EstimateRequest and StressTestRequest bytes (an encoded PNG, raw RGB and BGR frames with
// padded rows, a stress test with ground truth and a sweep) and 2,000 deterministic mutants
// of each through the request conversion, whose properties abort the test on violation; and
// the two faults found by reading for it, as regression tests.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "fuzz/mutate.h"
#include "fuzz/request_fuzz.cc"

namespace scat::serve {
namespace {

std::string Png(const cv::Mat& m) {
  std::vector<uchar> b;
  EXPECT_TRUE(cv::imencode(".png", m, b));
  return std::string(b.begin(), b.end());
}

std::vector<std::string> Seeds() {
  cv::Mat img(6, 10, CV_8UC3);
  cv::randu(img, 0, 255);
  pb::EstimateRequest encoded;
  encoded.mutable_image()->set_encoded(Png(img));
  pb::EstimateRequest raw;
  auto* r = raw.mutable_image()->mutable_raw();
  r->set_width(8);
  r->set_height(4);
  r->set_stride(30);
  r->set_format(pb::PIXEL_FORMAT_RGB8);
  r->set_data(std::string(30 * 3 + 24, '\x7f'));
  pb::EstimateRequest bgr = raw;
  bgr.mutable_image()->mutable_raw()->set_format(pb::PIXEL_FORMAT_BGR8);
  bgr.mutable_image()->mutable_raw()->set_stride(0);
  pb::StressTestRequest stress;
  stress.mutable_image()->set_encoded(Png(img));
  cv::Mat gt(6, 10, CV_16UC1, cv::Scalar(2560));
  stress.set_ground_truth_png16(Png(gt));
  stress.add_corruptions("snow");
  stress.add_corruptions("fog");
  stress.add_severities(1);
  stress.add_severities(5);
  return {encoded.SerializeAsString(), raw.SerializeAsString(), bgr.SerializeAsString(), stress.SerializeAsString()};
}

TEST(RequestFuzzReplay, SeedsDecodeAndMutantsKeepTheProperties) {
  const auto seeds = Seeds();
  // scripts/fuzz.sh's seed corpus for libFuzzer: these requests, written to a folder.
  if (const char* dir = std::getenv("SCAT_FUZZ_SEED_DIR")) {
    for (size_t i = 0; i < seeds.size(); ++i) {
      std::FILE* f = std::fopen((std::string(dir) + "/seed" + std::to_string(i) + ".bin").c_str(), "wb");
      ASSERT_NE(f, nullptr);
      std::fwrite(seeds[i].data(), 1, seeds[i].size(), f);
      std::fclose(f);
    }
  }
  pb::EstimateRequest e;
  ASSERT_TRUE(e.ParseFromString(seeds[1]));
  ASSERT_TRUE(DecodeFrame(e.image(), 1 << 20).ok());
  const auto r = fuzz::Replay(seeds, 2000, LLVMFuzzerTestOneInput, [](const std::string& in) {
    pb::EstimateRequest q;
    return q.ParseFromString(in) && DecodeFrame(q.image(), 1 << 20).ok();
  });
  ASSERT_EQ(r.failed, 0);
  EXPECT_EQ(r.total, 8000);
  EXPECT_GT(r.accepted, 0);
  EXPECT_LT(r.accepted, r.total);
}

// Two uint32 sides multiplied past int64: 4294967295 x 4294967295 wrapped negative, passed
// the pixel limit and the byte count, and reached cv::Mat with negative sides.
TEST(RequestFuzzReplay, HugeRawSidesAreOutOfRangeNotAnOverflow) {
  pb::Image image;
  auto* raw = image.mutable_raw();
  raw->set_width(4294967295u);
  raw->set_height(4294967295u);
  raw->set_format(pb::PIXEL_FORMAT_RGB8);
  raw->set_data("abc");
  auto f = DecodeFrame(image, int64_t{1} << 62);
  EXPECT_EQ(f.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(f.status().message(), "raw image of 4294967295x4294967295 has a side over 16384 pixels");
}

// A ground-truth PNG whose header declares 100000 x 100000 is refused from the header, before
// imdecode would allocate it.
TEST(RequestFuzzReplay, AGroundTruthLargerThanTheLimitsIsRefusedFromItsHeader) {
  std::string png = Png(cv::Mat(4, 4, CV_16UC1, cv::Scalar(256)));
  // IHDR width and height: big-endian at bytes 16-23.
  for (int i : {16, 20}) {
    png[i] = 0;
    png[i + 1] = 0x01;
    png[i + 2] = static_cast<char>(0x86);
    png[i + 3] = static_cast<char>(0xa0);  // 100000
  }
  auto gt = DecodeDepthPng16(png);
  EXPECT_EQ(gt.status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(gt.status().message(), "ground truth of 100000x100000 is over the image limits");
}

}  // namespace
}  // namespace scat::serve
