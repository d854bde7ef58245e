// Image decoding and encoding with limits, through OpenCV's codecs.
//
// Decoded images are 8-bit, 3-channel, BGR (OpenCV's order). PNG and JPEG sizes are read from
// the file header before decoding, so an over-large frame is refused without allocating it.
//
// Thread-safety: free functions.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <string_view>

#include "core/util/status.h"

namespace scat {

struct ImageLimits {
  // Largest width x height accepted. Default: 64 Mpixel (8K video is 33 Mpixel).
  int64_t max_pixels = 64LL * 1024 * 1024;
  // Largest side accepted. Default: 16384.
  int max_side = 16384;
};

// Width and height from a PNG or JPEG header; INVALID_ARGUMENT for other or malformed data.
struct ImageSize {
  int width = 0;
  int height = 0;
};
StatusOr<ImageSize> ProbeImageSize(std::string_view bytes);

// Decodes encoded PNG or JPEG bytes to 8-bit BGR (other formats OpenCV knows are refused:
// their headers are not size-checked). INVALID_ARGUMENT for empty, undecodable or other
// formats' data, OUT_OF_RANGE past the limits.
StatusOr<cv::Mat> DecodeImage(std::string_view bytes, const ImageLimits& limits = {});

// Reads and decodes a file. NOT_FOUND when missing.
StatusOr<cv::Mat> ReadImage(const std::string& path, const ImageLimits& limits = {});

// Whether a file name has an image extension this project decodes (png, jpg, jpeg;
// case-insensitive). Used by the tools that take a folder of images, so a folder's .bmp or
// .tiff files are skipped rather than failing to decode one by one.
bool HasImageExtension(const std::string& path);

// Encodes to PNG (any depth OpenCV's PNG writer takes: 8/16-bit, 1/3/4 channels).
StatusOr<std::string> EncodePng(const cv::Mat& image);

// Encodes to PNG and writes atomically.
Status WritePng(const std::string& path, const cv::Mat& image);

}  // namespace scat
