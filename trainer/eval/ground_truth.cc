// Ground-truth sources; see ground_truth.h.
#include "trainer/eval/ground_truth.h"

#include "core/io/depth_png.h"
#include "core/kitti/layout.h"
#include "core/kitti/velodyne.h"

namespace scat::eval {

const char* GtSourceName(GtSource source) {
  return source == GtSource::kVelodyne ? "velodyne" : "annotated";
}

StatusOr<GtSource> ParseGtSource(std::string_view name) {
  if (name == "velodyne") return GtSource::kVelodyne;
  if (name == "annotated") return GtSource::kAnnotated;
  return InvalidArgumentError("unknown ground truth '" + std::string(name) + "' (velodyne or annotated)");
}

std::string EntryName(const kitti::SplitEntry& e) {
  return e.folder + " " + std::to_string(e.frame) + " " + std::string(1, e.side);
}

StatusOr<cv::Mat> LoadGroundTruth(const std::string& data_root, const kitti::SplitEntry& e, GtSource source) {
  StatusOr<cv::Mat> gt = source == GtSource::kVelodyne
                             ? kitti::VelodyneDepthGt(data_root, e.folder, e.frame, e.side)
                             : ReadDepthPng(kitti::DepthGtPath(data_root, e.folder, e.frame, e.side));
  if (!gt.ok()) {
    return gt.status().WithContext(std::string(GtSourceName(source)) + " ground truth of '" + EntryName(e) + "'");
  }
  return gt;
}

}  // namespace scat::eval
