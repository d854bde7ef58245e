// The corruption registry and entry points; see corruption.h.
#include "core/corrupt/corruption.h"

#include <opencv2/core.hpp>

#include <string>

#include "core/corrupt/corruption_impl.h"
#include "core/corrupt/pil_resample.h"

namespace scat::corrupt {
namespace {

using internal::Context;
using Fn = StatusOr<cv::Mat> (*)(const cv::Mat&, int, Context&);

template <cv::Mat (*F)(const cv::Mat&, int, Context&)>
StatusOr<cv::Mat> Wrap(const cv::Mat& x, int s, Context& c) {
  return F(x, s, c);
}

struct Entry {
  CorruptionInfo info;
  Fn fn;
};

const std::vector<Entry>& Entries() {
  using G = CorruptionGroup;
  static const std::vector<Entry> kEntries = {
      {{"brightness", G::kWeatherLighting, true}, &Wrap<internal::Brightness>},
      {{"dark", G::kWeatherLighting, false}, &Wrap<internal::Dark>},
      {{"fog", G::kWeatherLighting, false}, &Wrap<internal::Fog>},
      {{"frost", G::kWeatherLighting, false}, &internal::Frost},
      {{"snow", G::kWeatherLighting, false}, &Wrap<internal::Snow>},
      {{"contrast", G::kWeatherLighting, true}, &Wrap<internal::Contrast>},
      {{"defocus_blur", G::kSensorMovement, true}, &Wrap<internal::DefocusBlur>},
      {{"glass_blur", G::kSensorMovement, false}, &Wrap<internal::GlassBlur>},
      {{"motion_blur", G::kSensorMovement, false}, &Wrap<internal::MotionBlur>},
      {{"zoom_blur", G::kSensorMovement, true}, &Wrap<internal::ZoomBlur>},
      {{"elastic_transform", G::kSensorMovement, false}, &Wrap<internal::ElasticTransform>},
      {{"color_quant", G::kSensorMovement, true}, &Wrap<internal::ColorQuant>},
      {{"gaussian_noise", G::kDataProcessing, false}, &Wrap<internal::GaussianNoise>},
      {{"impulse_noise", G::kDataProcessing, false}, &Wrap<internal::ImpulseNoise>},
      {{"shot_noise", G::kDataProcessing, false}, &Wrap<internal::ShotNoise>},
      {{"iso_noise", G::kDataProcessing, false}, &Wrap<internal::IsoNoise>},
      {{"pixelate", G::kDataProcessing, true}, &Wrap<internal::Pixelate>},
      {{"jpeg_compression", G::kDataProcessing, true}, &internal::JpegCompression},
  };
  return kEntries;
}

const Entry* Lookup(std::string_view name) {
  for (const auto& e : Entries())
    if (e.info.name == name) return &e;
  return nullptr;
}

Status CheckImage(const cv::Mat& rgb) {
  if (rgb.empty() || rgb.rows == 0 || rgb.cols == 0) return InvalidArgumentError("empty image");
  if (rgb.type() != CV_8UC3)
    return InvalidArgumentError("expected an 8-bit 3-channel RGB image, got type " +
                                std::to_string(rgb.type()) + " with " + std::to_string(rgb.channels()) +
                                " channel(s)");
  return Status::Ok();
}

}  // namespace

const char* GroupName(CorruptionGroup group) {
  switch (group) {
    case CorruptionGroup::kWeatherLighting: return "weather & lighting";
    case CorruptionGroup::kSensorMovement: return "sensor & movement";
    case CorruptionGroup::kDataProcessing: return "data & processing";
  }
  return "?";
}

const std::vector<CorruptionInfo>& ListCorruptions() {
  static const std::vector<CorruptionInfo> kList = [] {
    std::vector<CorruptionInfo> v;
    for (const auto& e : Entries()) v.push_back(e.info);
    return v;
  }();
  return kList;
}

StatusOr<CorruptionInfo> FindCorruption(std::string_view name) {
  if (const Entry* e = Lookup(name)) return e->info;
  std::string known;
  for (const auto& e : Entries()) known += (known.empty() ? "" : ", ") + e.info.name;
  return InvalidArgumentError("unknown corruption '" + std::string(name) + "'; known: " + known);
}

StatusOr<cv::Mat> Corrupt(const cv::Mat& rgb, std::string_view name, int severity,
                          const CorruptOptions& options) {
  const Entry* e = Lookup(name);
  if (!e) return FindCorruption(name).status();
  if (severity < 1 || severity > 5)
    return InvalidArgumentError("severity must be 1-5, got " + std::to_string(severity));
  RETURN_IF_ERROR(CheckImage(rgb));
  cv::Mat x = rgb.isContinuous() ? rgb : rgb.clone();
  NumpyRandom rng(options.seed);
  Context ctx{rng, options};
  try {
    return e->fn(x, severity - 1, ctx);
  } catch (const cv::Exception& ex) {
    return InternalError(std::string(name) + ": OpenCV error: " + ex.what());
  }
}

StatusOr<cv::Mat> ResizeLanczos(const cv::Mat& rgb, int width, int height) {
  RETURN_IF_ERROR(CheckImage(rgb));
  if (width <= 0 || height <= 0) return InvalidArgumentError("target size must be positive");
  return PilResize(rgb, width, height, PilFilter::kLanczos);
}

}  // namespace scat::corrupt
