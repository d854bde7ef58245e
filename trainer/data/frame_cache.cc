#include "trainer/data/frame_cache.h"

#include <opencv2/imgproc.hpp>

#include "core/corrupt/corruption.h"
#include "core/io/image.h"

namespace scat::train {

StatusOr<cv::Mat> FrameCache::Get(const std::string& path, int width, int height) {
  const std::string key = path + '@' + std::to_string(width) + 'x' + std::to_string(height);
  if (capacity_ > 0) {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = frames_.find(key);
    if (it != frames_.end()) {
      ++hits_;
      return it->second;
    }
  }
  ASSIGN_OR_RETURN(cv::Mat bgr, ReadImage(path));
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  ASSIGN_OR_RETURN(cv::Mat resized, corrupt::ResizeLanczos(rgb, width, height));
  std::lock_guard<std::mutex> lock(mu_);
  ++misses_;
  const size_t size = resized.total() * resized.elemSize();
  // Two workers may decode the same frame at once; the first one stored wins.
  if (capacity_ > 0 && bytes_ + size <= capacity_ && frames_.emplace(key, resized).second) bytes_ += size;
  return resized;
}

size_t FrameCache::bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return bytes_;
}

size_t FrameCache::hits() const {
  std::lock_guard<std::mutex> lock(mu_);
  return hits_;
}

size_t FrameCache::misses() const {
  std::lock_guard<std::mutex> lock(mu_);
  return misses_;
}

}  // namespace scat::train
