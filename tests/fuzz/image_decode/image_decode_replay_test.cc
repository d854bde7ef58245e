// The image_decode fuzz target (fuzz/image_decode_fuzz.cc) replayed in the ordinary build:
// small PNG and JPEG seeds decode to their size, and 2,000 deterministic mutants of each run
// through the target (decoded images 8-bit BGR, within the limits, the header's size).
// scripts/fuzz.sh runs the same target under libFuzzer with AddressSanitizer and UBSan.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "fuzz/image_decode_fuzz.cc"
#include "fuzz/mutate.h"

namespace scat {
namespace {

TEST(ImageDecodeFuzzReplay, SeedsDecodeAndMutantsKeepTheProperties) {
  cv::Mat img(24, 40, CV_8UC3);
  cv::randu(img, 0, 255);
  std::vector<std::string> seeds;
  for (const char* ext : {".png", ".jpg"}) {
    std::vector<uchar> buf;
    ASSERT_TRUE(cv::imencode(ext, img, buf));
    seeds.emplace_back(buf.begin(), buf.end());
    auto d = DecodeImage(seeds.back());
    ASSERT_TRUE(d.ok()) << d.status();
    EXPECT_EQ(d->cols, 40);
    EXPECT_EQ(d->rows, 24);
  }
  const auto r =
      fuzz::Replay(seeds, 2000, LLVMFuzzerTestOneInput, [](const std::string& in) { return DecodeImage(in).ok(); });
  ASSERT_EQ(r.failed, 0);
  EXPECT_EQ(r.total, 4000);
  EXPECT_GT(r.accepted, 0);
  EXPECT_LT(r.accepted, r.total);
}

}  // namespace
}  // namespace scat
