#include "core/io/image.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <vector>

#include "core/io/file.h"

namespace scat {

namespace {
uint32_t BigEndian(const unsigned char* p, int n) {
  uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}
}  // namespace

StatusOr<ImageSize> ProbeImageSize(std::string_view bytes) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t n = bytes.size();
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n >= 8 && std::equal(kPng, kPng + 8, p)) {
    if (n < 24 || std::string_view(bytes.data() + 12, 4) != "IHDR")
      return InvalidArgumentError("malformed PNG: no IHDR chunk");
    return ImageSize{static_cast<int>(BigEndian(p + 16, 4)), static_cast<int>(BigEndian(p + 20, 4))};
  }
  if (n >= 3 && p[0] == 0xFF && p[1] == 0xD8) {
    size_t i = 2;
    while (i + 4 <= n) {
      if (p[i] != 0xFF) return InvalidArgumentError("malformed JPEG: bad marker");
      unsigned char marker = p[i + 1];
      if (marker == 0xFF) { ++i; continue; }
      if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) { i += 2; continue; }
      uint32_t len = BigEndian(p + i + 2, 2);
      bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
      if (sof) {
        if (i + 9 > n) break;
        return ImageSize{static_cast<int>(BigEndian(p + i + 7, 2)), static_cast<int>(BigEndian(p + i + 5, 2))};
      }
      if (marker == 0xDA || len < 2) break;
      i += 2 + len;
    }
    return InvalidArgumentError("malformed JPEG: no frame header (SOF) found");
  }
  return InvalidArgumentError("not a PNG or JPEG header");
}

namespace {
Status CheckLimits(int w, int h, const ImageLimits& limits) {
  if (w <= 0 || h <= 0)
    return InvalidArgumentError("image has no pixels (" + std::to_string(w) + "x" + std::to_string(h) + ")");
  if (w > limits.max_side || h > limits.max_side ||
      static_cast<int64_t>(w) * h > limits.max_pixels)
    return OutOfRangeError("image " + std::to_string(w) + "x" + std::to_string(h) +
                           " exceeds the limit of " + std::to_string(limits.max_pixels) + " pixels / " +
                           std::to_string(limits.max_side) + " per side");
  return Status::Ok();
}
}  // namespace

StatusOr<cv::Mat> DecodeImage(std::string_view bytes, const ImageLimits& limits) {
  if (bytes.empty()) return InvalidArgumentError("empty image data");
  // Only what the probe reads as PNG or JPEG reaches a decoder, its size checked first. OpenCV
  // would also take bytes the probe refuses (libjpeg skips junk to a later frame header) and
  // any other format it knows (TIFF, PNM, DICOM, JPEG 2000, GDAL's), allocating what their
  // headers declare before any limit applies: a 199-byte input found by libFuzzer on
  // 2026-12-24 took 2.16 GB (fuzz/known/).
  auto size = ProbeImageSize(bytes);
  if (!size.ok()) return InvalidArgumentError("cannot decode image: unknown or malformed format");
  RETURN_IF_ERROR(CheckLimits(size->width, size->height, limits));
  cv::Mat img;
  try {
    cv::Mat buf(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
    img = cv::imdecode(buf, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    return InvalidArgumentError(std::string("cannot decode image: ") + e.what());
  }
  if (img.empty()) return InvalidArgumentError("cannot decode image: corrupt or truncated data");
  RETURN_IF_ERROR(CheckLimits(img.cols, img.rows, limits));
  return img;
}

StatusOr<cv::Mat> ReadImage(const std::string& path, const ImageLimits& limits) {
  ASSIGN_OR_RETURN(std::string bytes, ReadFile(path));
  auto img = DecodeImage(bytes, limits);
  if (!img.ok()) return img.status().WithContext(path);
  return img;
}

bool HasImageExtension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e == ".png" || e == ".jpg" || e == ".jpeg";
}

StatusOr<std::string> EncodePng(const cv::Mat& image) {
  if (image.empty()) return InvalidArgumentError("cannot encode an empty image");
  std::vector<unsigned char> buf;
  try {
    if (!cv::imencode(".png", image, buf)) return InternalError("PNG encoding failed");
  } catch (const cv::Exception& e) {
    return InvalidArgumentError(std::string("PNG encoding failed: ") + e.what());
  }
  return std::string(buf.begin(), buf.end());
}

Status WritePng(const std::string& path, const cv::Mat& image) {
  ASSIGN_OR_RETURN(std::string bytes, EncodePng(image));
  return WriteFileAtomic(path, bytes);
}

}  // namespace scat
