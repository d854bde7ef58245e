// FrostTextures: the set of frost overlay images that the `frost` corruption blends in.
//
// The official KITTI-C textures (imagecorruptions' frost1.png ... frost6.jpg) are third-party
// files that the project does not ship; `Load(dir)` reads them from a folder for exact parity.
// `Procedural()` returns six generated ice-crystal textures (same count, similar sizes and
// brightness), the default. As in the original, textures are kept in OpenCV's BGR order and
// only the first five can be drawn (`np.random.randint(5)`).
//
// Thread-safety: immutable once built; share freely through the shared_ptr.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "core/util/status.h"

namespace scat::corrupt {

class FrostTextures {
 public:
  // Reads frost1.png, frost2.png, frost3.png, frost4.jpg, frost5.jpg, frost6.jpg from `dir`.
  // NOT_FOUND / INVALID_ARGUMENT naming the file that is missing or unreadable.
  static StatusOr<std::shared_ptr<const FrostTextures>> Load(const std::string& dir);

  // The generated set (built once per process, then shared).
  static std::shared_ptr<const FrostTextures> Procedural();

  // REQUIRES: 0 <= i < count(). 8-bit BGR.
  const cv::Mat& texture(int i) const { return textures_[i]; }
  int count() const { return static_cast<int>(textures_.size()); }
  // "official:<dir>" or "procedural".
  const std::string& source() const { return source_; }

 private:
  FrostTextures(std::vector<cv::Mat> t, std::string source)
      : textures_(std::move(t)), source_(std::move(source)) {}
  std::vector<cv::Mat> textures_;
  std::string source_;
};

}  // namespace scat::corrupt
