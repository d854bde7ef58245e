// Fuzz target: image bytes as a request carries them (PNG or JPEG through OpenCV, behind the
// size limits). Properties: no crash; a decoded image is 3-channel 8-bit, within the limits,
// and as large as its header said (ProbeImageSize) whenever both succeed.
#include <cstdint>
#include <string_view>

#include "core/io/image.h"
#include "fuzz/fuzz_check.h"

using scat::fuzz::Check;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  scat::ImageLimits limits;
  limits.max_pixels = 4 * 1024 * 1024;  // keep one input's work small
  limits.max_side = 4096;
  auto probed = scat::ProbeImageSize(bytes);
  auto image = scat::DecodeImage(bytes, limits);
  if (image.ok()) {
    Check(image->type() == CV_8UC3, "decoded image is 8-bit, 3 channels");
    Check(static_cast<int64_t>(image->cols) * image->rows <= limits.max_pixels, "decoded image within the pixel limit");
    Check(image->cols <= limits.max_side && image->rows <= limits.max_side, "decoded image within the side limit");
    if (probed.ok()) Check(probed->width == image->cols && probed->height == image->rows, "header size = decoded size");
  }
  return 0;
}
