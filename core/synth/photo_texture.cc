#include "core/synth/photo_texture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include <opencv2/imgproc.hpp>

#include "core/io/image.h"

namespace scat::synth {
namespace fs = std::filesystem;

StatusOr<std::vector<std::string>> ListPhotos(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return NotFoundError("photo texture folder " + dir + " does not exist");
  std::vector<std::string> out;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    if (HasImageExtension(it->path().string())) out.push_back(it->path().string());  // what ReadImage decodes
  }
  if (ec) return InternalError("cannot list " + dir + ": " + ec.message());
  if (out.empty()) return NotFoundError("no .png or .jpg photographs under " + dir);
  std::sort(out.begin(), out.end());
  return out;
}

StatusOr<std::vector<Texture>> MakePhotoTextures(const std::vector<std::string>& paths,
                                                 const PhotoTextureOptions& o, uint32_t seed) {
  if (o.crops_per_image < 1) return InvalidArgumentError("crops_per_image must be at least 1");
  if (o.crop_px < 2 || (o.crop_px & (o.crop_px - 1)) != 0)
    return InvalidArgumentError("crop_px must be a power of two, at least 2");
  if (!(o.min_crop_share > 0 && o.min_crop_share <= o.max_crop_share && o.max_crop_share <= 1))
    return InvalidArgumentError("crop shares must satisfy 0 < min <= max <= 1");
  if (!(o.texel_m > 0) || !(o.mean_albedo > 0 && o.mean_albedo < 1))
    return InvalidArgumentError("texel_m must be positive and mean_albedo in (0, 1)");
  if (o.max_images < 1) return InvalidArgumentError("max_images must be at least 1");
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  // sRGB 8-bit → linear.
  float lut[256];
  for (int i = 0; i < 256; ++i) {
    const float c = i / 255.0f;
    lut[i] = c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
  }
  std::vector<Texture> out;
  const size_t n = std::min(paths.size(), static_cast<size_t>(o.max_images));
  for (size_t i = 0; i < n; ++i) {
    // The project's bounded decoder: sizes read from the header before anything is allocated.
    auto read = ReadImage(paths[i]);
    if (!read.ok()) return DataLossError("photo texture " + read.status().message());  // names the file
    const cv::Mat& bgr = *read;
    const int shorter = std::min(bgr.cols, bgr.rows);
    for (int c = 0; c < o.crops_per_image; ++c) {
      const float share = o.min_crop_share + (o.max_crop_share - o.min_crop_share) * unit(rng);
      const int side = std::max(2, static_cast<int>(share * shorter));
      const int x0 = static_cast<int>(unit(rng) * (bgr.cols - side));
      const int y0 = static_cast<int>(unit(rng) * (bgr.rows - side));
      cv::Mat crop;
      cv::resize(bgr(cv::Rect(x0, y0, side, side)), crop, cv::Size(o.crop_px, o.crop_px), 0, 0, cv::INTER_AREA);
      std::vector<Vec3> lin(static_cast<size_t>(o.crop_px) * o.crop_px);
      double luminance = 0;
      for (int y = 0; y < o.crop_px; ++y)
        for (int x = 0; x < o.crop_px; ++x) {
          const cv::Vec3b p = crop.at<cv::Vec3b>(y, x);
          const Vec3 v = V(lut[p[2]], lut[p[1]], lut[p[0]]);
          lin[static_cast<size_t>(y) * o.crop_px + x] = v;
          luminance += 0.2126 * v.x + 0.7152 * v.y + 0.0722 * v.z;
        }
      luminance /= static_cast<double>(lin.size());
      const float gain = static_cast<float>(o.mean_albedo / std::max(luminance, 1e-3));
      const int k = o.crop_px, tile = 2 * k;
      out.emplace_back(tile, tile, o.texel_m, [&](int x, int y) {
        const int sx = x < k ? x : tile - 1 - x, sy = y < k ? y : tile - 1 - y;  // mirrored: no seams
        return lin[static_cast<size_t>(sy) * k + sx] * gain;
      });
    }
  }
  return out;
}

}  // namespace scat::synth
