// Fuzz target: a whole EstimateRequest and StressTestRequest as protobuf bytes, through the
// server's request conversion (server/rpc/proto_convert: DecodeFrame for encoded and raw
// frames, DecodeDepthPng16 for ground truth) and the robustness sweep's rules.
// Properties (abort on violation): no throw, no crash; a decoded frame is 8-bit 3-channel
// and within the pixel limit; a raw frame's view lies inside the request's bytes (every
// pixel is read, so AddressSanitizer sees any overrun); a decoded ground truth is float depth;
// a resolved sweep names each corruption once and only severities 1-5.
#include <opencv2/core.hpp>

#include <cstdint>
#include <set>
#include <string>

#include "core/metrics/robustness_sweep.h"
#include "fuzz/fuzz_check.h"
#include "server/rpc/proto_convert.h"

namespace scat::fuzz {

inline constexpr int64_t kRequestFuzzMaxPixels = 1 << 20;

inline void CheckFrame(const scatdepth::v1::Image& image) {
  auto f = serve::DecodeFrame(image, kRequestFuzzMaxPixels);
  if (!f.ok()) return;
  Check(!f->image.empty() && f->image.type() == CV_8UC3, "request: a decoded frame is 8-bit 3-channel");
  Check(static_cast<int64_t>(f->image.total()) <= kRequestFuzzMaxPixels, "request: a frame within the pixel limit");
  if (image.has_raw()) {
    const uint8_t* begin = reinterpret_cast<const uint8_t*>(image.raw().data().data());
    const uint8_t* last = f->image.ptr<uint8_t>(f->image.rows - 1) + f->image.cols * 3;
    Check(f->image.data >= begin && last <= begin + image.raw().data().size(),
          "request: a raw frame's view lies inside the request's bytes");
  }
  const cv::Mat rgb = serve::ToRgb(*f);
  Check(rgb.size() == f->image.size() && rgb.type() == CV_8UC3, "request: the RGB frame has the frame's size");
  volatile double sum = cv::sum(rgb)[0];  // reads every pixel
  (void)sum;
}

}  // namespace scat::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace pb = ::scatdepth::v1;
  using scat::fuzz::Check;
  pb::EstimateRequest estimate;
  if (estimate.ParseFromArray(data, static_cast<int>(size))) scat::fuzz::CheckFrame(estimate.image());
  pb::StressTestRequest stress;
  if (stress.ParseFromArray(data, static_cast<int>(size))) {
    scat::fuzz::CheckFrame(stress.image());
    if (!stress.ground_truth_png16().empty()) {
      auto gt = scat::serve::DecodeDepthPng16(stress.ground_truth_png16());
      if (gt.ok()) Check(gt->type() == CV_32FC1 && !gt->empty(), "request: ground truth decodes to float depth");
    }
    const std::vector<std::string> corruptions(stress.corruptions().begin(), stress.corruptions().end());
    const std::vector<int> severities(stress.severities().begin(), stress.severities().end());
    auto sweep = scat::metrics::ResolveSweep(corruptions, severities);
    if (sweep.ok()) {
      const std::set<std::string> names(sweep->corruptions.begin(), sweep->corruptions.end());
      Check(names.size() == sweep->corruptions.size() && names.size() <= 18, "request: each corruption once");
      for (int s : sweep->severities) Check(s >= 1 && s <= 5, "request: severities 1-5");
    }
  }
  return 0;
}
