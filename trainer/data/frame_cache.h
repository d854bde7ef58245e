// Decoded, resized training frames kept in memory and shared by the data loader's workers.
//
// Every training sample decodes its target and source frames and resizes them (Lanczos) to
// the training size; a KITTI frame is a 1242x375 PNG, so on 2 cores this work competed with
// the training step itself (the loader waited 7-9 % of each step fine-tuning on the real
// clip). Each frame is used by up to three samples per epoch (as target and as neighbour) and
// again every epoch: the cache keeps the resized 8-bit RGB image the first time, up to a byte
// budget, after which further frames are decoded each time as before (no eviction: with
// uniformly shuffled samples every frame is equally likely to be needed next).
//
// Values are what ReadImage + BGR→RGB + ResizeLanczos give, so a run is identical with or
// without the cache. Returned images share memory with the cache: callers must not write to
// them (flip into a new image).
//
// Thread-safe.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <mutex>
#include <string>
#include <unordered_map>

#include "core/util/status.h"

namespace scat::train {

class FrameCache {
 public:
  // `capacity_bytes` 0 disables the cache (every Get decodes).
  explicit FrameCache(size_t capacity_bytes) : capacity_(capacity_bytes) {}

  // The image at `path` as 8-bit RGB at width x height.
  StatusOr<cv::Mat> Get(const std::string& path, int width, int height);

  size_t bytes() const;   // held now
  size_t hits() const;    // Gets answered from memory
  size_t misses() const;  // Gets that decoded

 private:
  const size_t capacity_;
  mutable std::mutex mu_;
  std::unordered_map<std::string, cv::Mat> frames_;
  size_t bytes_ = 0, hits_ = 0, misses_ = 0;
};

}  // namespace scat::train
