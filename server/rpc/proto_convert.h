// Proto <-> core conversions of the depth service: frames in, depth maps, timings, model
// identity and stress reports out. Nothing here talks to the network or the engine.
//
// Thread-safety: free functions.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>

#include "core/estimator/depth_estimator.h"
#include "core/util/status.h"
#include "scatdepth/v1/depth_service.pb.h"
#include "server/engine/depth_engine.h"
#include "server/stress/stress_test.h"

namespace scat::serve {

namespace pb = ::scatdepth::v1;

struct DecodedFrame {
  cv::Mat image;  // 8-bit, 3 channels; for raw frames a view of the request's bytes
  PixelOrder order = PixelOrder::kBgr;
};

// INVALID_ARGUMENT for a missing, undecodable or inconsistent image (raw: zero size,
// unspecified format, stride below width x 3, too few bytes); OUT_OF_RANGE above
// `max_pixels`. A raw frame's Mat points into `image`, which must outlive it.
StatusOr<DecodedFrame> DecodeFrame(const pb::Image& image, int64_t max_pixels);

// The frame as 8-bit RGB (a copy when it has to be converted).
cv::Mat ToRgb(const DecodedFrame& frame);

// A uint16 PNG (metres x 256) to CV_32FC1 metres. INVALID_ARGUMENT unless it decodes to
// one 16-bit channel.
StatusOr<cv::Mat> DecodeDepthPng16(const std::string& bytes);

// Fills depth, size, stats, model and the engine's timings (not total_seconds).
// INTERNAL when an encoder fails.
Status FillEstimateResponse(const FrameResult& result, pb::OutputFormat format, pb::EstimateResponse* out);

void ToProto(const ModelIdentity& id, pb::ModelRef* out);
void ToProto(const StressCaseResult& c, pb::StressCase* out);
void ToProto(const StressTestResult& r, pb::StressReport* out);

}  // namespace scat::serve
