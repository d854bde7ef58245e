#include "server/rpc/proto_convert.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstring>
#include <vector>

#include "core/estimator/depth_stats.h"
#include "core/io/colormap.h"
#include "core/io/depth_png.h"
#include "core/io/image.h"

namespace scat::serve {

StatusOr<DecodedFrame> DecodeFrame(const pb::Image& image, int64_t max_pixels) {
  DecodedFrame f;
  switch (image.source_case()) {
    case pb::Image::kEncoded: {
      ImageLimits limits;
      limits.max_pixels = max_pixels;
      ASSIGN_OR_RETURN(f.image, DecodeImage(image.encoded(), limits));
      f.order = PixelOrder::kBgr;
      return f;
    }
    case pb::Image::kRaw: {
      const pb::RawImage& raw = image.raw();
      const int64_t w = raw.width(), h = raw.height();
      if (w == 0 || h == 0) return InvalidArgumentError("raw image has zero width or height");
      // Each side first: two uint32 sides multiply past int64 (found by reading for the
      // request fuzz target: 2^32-1 squared wrapped negative and passed the pixel limit).
      const int64_t max_side = ImageLimits{}.max_side;
      if (w > max_side || h > max_side)
        return OutOfRangeError("raw image of " + std::to_string(w) + "x" + std::to_string(h) + " has a side over " +
                               std::to_string(max_side) + " pixels");
      if (w * h > max_pixels)
        return OutOfRangeError("frame of " + std::to_string(w) + "x" + std::to_string(h) + " = " +
                               std::to_string(w * h) + " pixels is over the limit of " +
                               std::to_string(max_pixels));
      if (raw.format() != pb::PIXEL_FORMAT_RGB8 && raw.format() != pb::PIXEL_FORMAT_BGR8)
        return InvalidArgumentError("raw image needs format PIXEL_FORMAT_RGB8 or PIXEL_FORMAT_BGR8");
      const int64_t stride = raw.stride() == 0 ? w * 3 : raw.stride();  // ≤ 2^32: stride x h fits int64
      if (stride < w * 3)
        return InvalidArgumentError("raw image stride " + std::to_string(stride) + " is below width x 3 = " +
                                    std::to_string(w * 3));
      const int64_t need = stride * (h - 1) + w * 3;
      if (static_cast<int64_t>(raw.data().size()) < need)
        return InvalidArgumentError("raw image of " + std::to_string(w) + "x" + std::to_string(h) + " with stride " +
                                    std::to_string(stride) + " needs " + std::to_string(need) + " bytes, got " +
                                    std::to_string(raw.data().size()));
      f.image = cv::Mat(static_cast<int>(h), static_cast<int>(w), CV_8UC3,
                        const_cast<char*>(raw.data().data()), static_cast<size_t>(stride));
      f.order = raw.format() == pb::PIXEL_FORMAT_RGB8 ? PixelOrder::kRgb : PixelOrder::kBgr;
      return f;
    }
    default:
      return InvalidArgumentError("request has no image (set image.encoded or image.raw)");
  }
}

cv::Mat ToRgb(const DecodedFrame& frame) {
  if (frame.order == PixelOrder::kRgb) return frame.image;
  cv::Mat rgb;
  cv::cvtColor(frame.image, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

StatusOr<cv::Mat> DecodeDepthPng16(const std::string& bytes) {
  // The header's size is checked before anything is decoded: a few hundred bytes of PNG can
  // declare a 100000 x 100000 image, which imdecode would allocate.
  auto size = ProbeImageSize(bytes);
  if (!size.ok()) return InvalidArgumentError("ground truth does not decode as an image: " + size.status().message());
  const ImageLimits limits;
  if (size->width > limits.max_side || size->height > limits.max_side ||
      int64_t{size->width} * size->height > limits.max_pixels)
    return OutOfRangeError("ground truth of " + std::to_string(size->width) + "x" + std::to_string(size->height) +
                           " is over the image limits");
  cv::Mat png;
  try {
    png = cv::imdecode(std::vector<uchar>(bytes.begin(), bytes.end()), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return InvalidArgumentError(std::string("ground truth does not decode: ") + e.what());
  }
  if (png.empty()) return InvalidArgumentError("ground truth does not decode as an image");
  if (png.type() != CV_16UC1) return InvalidArgumentError("ground truth must be a single-channel 16-bit PNG");
  return Uint16ToDepth(png);
}

Status FillEstimateResponse(const FrameResult& result, pb::OutputFormat format, pb::EstimateResponse* out) {
  const cv::Mat& depth = result.depth.depth;
  if (format == pb::OUTPUT_FORMAT_UNSPECIFIED) format = pb::OUTPUT_FORMAT_FLOAT32;
  out->set_output_format(format);
  out->set_width(depth.cols);
  out->set_height(depth.rows);
  switch (format) {
    case pb::OUTPUT_FORMAT_PNG16: {
      ASSIGN_OR_RETURN(cv::Mat u16, DepthToUint16(depth));
      ASSIGN_OR_RETURN(*out->mutable_depth(), EncodePng(u16));
      break;
    }
    case pb::OUTPUT_FORMAT_COLOR_PNG: {
      ASSIGN_OR_RETURN(cv::Mat bgr, ColorizeDisparity(result.depth.disparity));
      ASSIGN_OR_RETURN(*out->mutable_depth(), EncodePng(bgr));
      break;
    }
    default: {
      const cv::Mat c = depth.isContinuous() ? depth : depth.clone();
      out->set_depth(reinterpret_cast<const char*>(c.data), c.total() * sizeof(float));
    }
  }
  ASSIGN_OR_RETURN(const DepthStats stats, ComputeDepthStats(depth));
  auto* st = out->mutable_stats();
  st->set_min(stats.min);
  st->set_max(stats.max);
  st->set_mean(stats.mean);
  st->set_median(stats.median);
  ToProto(result.model->identity, out->mutable_model());
  auto* t = out->mutable_timings();
  t->set_queue_seconds(result.queue_seconds);
  t->set_inference_seconds(result.inference_seconds);
  t->set_batch_size(result.batch_size);
  return Status::Ok();
}

void ToProto(const ModelIdentity& id, pb::ModelRef* out) {
  out->set_model_id(id.model_id);
  out->set_version(id.version);
  out->set_training_mode(id.training_mode);
}

namespace {
void ToProto(const metrics::DepthErrors& e, pb::DepthErrors* out) {
  out->set_abs_rel(e.abs_rel);
  out->set_sq_rel(e.sq_rel);
  out->set_rmse(e.rmse);
  out->set_rmse_log(e.rmse_log);
  out->set_a1(e.a1);
  out->set_a2(e.a2);
  out->set_a3(e.a3);
}
}  // namespace

void ToProto(const StressCaseResult& c, pb::StressCase* out) {
  out->set_corruption(c.corruption);
  out->set_severity(c.severity);
  ToProto(c.vs_clean, out->mutable_vs_clean());
  out->set_has_ground_truth(c.vs_ground_truth.has_value());
  if (c.vs_ground_truth) ToProto(*c.vs_ground_truth, out->mutable_vs_ground_truth());
}

void ToProto(const StressTestResult& r, pb::StressReport* out) {
  for (const auto& c : r.cases) ToProto(c, out->add_cases());
  for (const auto& c : r.summary.corruptions) {
    auto* s = out->add_corruptions();
    s->set_corruption(c.corruption);
    s->set_abs_rel(c.abs_rel);
    s->set_a1(c.a1);
    s->set_dee(c.dee);
    s->set_ce(c.ce);
    s->set_rr(c.rr);
  }
  out->set_dee_clean(r.summary.dee_clean);
  out->set_mce(r.summary.mce);
  out->set_mrr(r.summary.mrr);
  out->set_reference(r.against_ground_truth ? "ground_truth" : "clean_prediction");
  if (r.model) ToProto(r.model->identity, out->mutable_model());
  out->set_total_seconds(r.seconds);
}

}  // namespace scat::serve
