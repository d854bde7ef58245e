#include "trainer/data/samples.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/io/file.h"
#include "core/io/image.h"
#include "core/kitti/calib.h"
#include "core/kitti/layout.h"

namespace scat::train {
namespace fs = std::filesystem;

std::vector<int> DefaultFrameIds() { return {0, -1, 1}; }

bool HasStereoFrame(const std::vector<int>& frame_ids) {
  return std::find(frame_ids.begin(), frame_ids.end(), kStereoFrameId) != frame_ids.end();
}

bool HasTemporalSource(const std::vector<int>& frame_ids) {
  return std::any_of(frame_ids.begin(), frame_ids.end(), [](int id) { return id != 0 && id != kStereoFrameId; });
}

namespace {

Status CheckFrameIds(const std::vector<int>& ids) {
  if (ids.empty() || ids[0] != 0) return InvalidArgumentError("frame ids must start with 0 (the target frame)");
  return Status::Ok();
}

bool Exists(const std::string& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

}  // namespace

StatusOr<SampleList> KittiSamples(const std::string& root, const std::vector<kitti::SplitEntry>& entries,
                                  const std::vector<int>& frame_ids, double stereo_baseline) {
  RETURN_IF_ERROR(CheckFrameIds(frame_ids));
  const bool with_stereo = HasStereoFrame(frame_ids);
  std::map<std::string, kitti::CamToCamCalibration> calibrations;  // by date
  auto camera_of = [&](const std::string& date, int camera) -> StatusOr<const kitti::RectifiedCamera*> {
    auto it = calibrations.find(date);
    if (it == calibrations.end()) {
      ASSIGN_OR_RETURN(auto calib, kitti::ReadCamToCam(kitti::CamToCamPath(root, date)));
      it = calibrations.emplace(date, std::move(calib)).first;
    }
    auto cam = it->second.cameras.find(camera);
    if (cam == it->second.cameras.end()) {
      return NotFoundError("camera " + std::to_string(camera) + " is not in " + kitti::CamToCamPath(root, date));
    }
    return &cam->second;
  };
  SampleList out;
  for (const auto& e : entries) {
    const std::string date = kitti::DateOfFolder(e.folder);
    const char other_side = e.side == 'l' ? 'r' : 'l';
    ASSIGN_OR_RETURN(const kitti::RectifiedCamera* cam, camera_of(date, kitti::CameraOfSide(e.side)));
    SampleRef s;
    ASSIGN_OR_RETURN(s.intrinsics, kitti::NormalizedIntrinsicsOf(*cam));
    if (with_stereo) {
      // P_rect_0i[0][3] = fx · x_i of camera i in rectified camera-0 coordinates.
      ASSIGN_OR_RETURN(const kitti::RectifiedCamera* other, camera_of(date, kitti::CameraOfSide(other_side)));
      s.stereo_baseline_m = std::abs(cam->P_rect[3] / cam->P_rect[0] - other->P_rect[3] / other->P_rect[0]);
    }
    s.label = e.folder + " " + std::to_string(e.frame) + " " + e.side;
    s.depth_gt = kitti::DepthGtPath(root, e.folder, e.frame, e.side);
    bool complete = true;
    for (int id : frame_ids) {
      const bool stereo = id == kStereoFrameId;
      if (stereo) s.stereo_tx = e.side == 'l' ? -stereo_baseline : stereo_baseline;
      std::string path = stereo ? kitti::ImagePath(root, e.folder, e.frame, other_side)
                                : kitti::ImagePath(root, e.folder, e.frame + id, e.side);
      if (!Exists(path)) {
        if (id == 0) return NotFoundError("target frame of '" + s.label + "' not found: " + path);
        complete = false;
        break;
      }
      s.frames.push_back(std::move(path));
    }
    if (complete) {
      out.samples.push_back(std::move(s));
    } else {
      ++out.skipped_missing_neighbours;
    }
  }
  return out;
}

StatusOr<NormalizedIntrinsics> ReadVideoIntrinsics(const std::string& path) {
  ASSIGN_OR_RETURN(auto text, ReadFile(path));
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream in(line);
    double fx, fy, cx, cy, w, h;
    std::string extra;
    if (!(in >> fx >> fy >> cx >> cy >> w >> h) || (in >> extra) || fx <= 0 || fy <= 0 || w <= 0 || h <= 0) {
      return InvalidArgumentError(path + ": expected one line 'fx fy cx cy width height' (pixels), got '" + line + "'");
    }
    return NormalizedIntrinsics{fx / w, fy / h, cx / w, cy / h};
  }
  return InvalidArgumentError(path + ": no 'fx fy cx cy width height' line");
}

StatusOr<SampleList> VideoFolderSamples(const std::string& folder, const std::string& intrinsics_path,
                                        const std::vector<int>& frame_ids) {
  RETURN_IF_ERROR(CheckFrameIds(frame_ids));
  if (HasStereoFrame(frame_ids)) return InvalidArgumentError("a video folder has one camera: no stereo frame 's'");
  ASSIGN_OR_RETURN(auto intrinsics, ReadVideoIntrinsics(intrinsics_path));
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.is_regular_file() && HasImageExtension(entry.path().string())) files.push_back(entry.path().string());
  }
  if (ec) return NotFoundError("cannot read video folder " + folder + ": " + ec.message());
  if (files.empty()) return NotFoundError("no PNG/JPEG frames in " + folder);
  std::sort(files.begin(), files.end());
  SampleList out;
  const int n = static_cast<int>(files.size());
  for (int i = 0; i < n; ++i) {
    SampleRef s;
    s.intrinsics = intrinsics;
    s.label = fs::path(files[i]).filename().string();
    bool complete = true;
    for (int id : frame_ids) {
      if (i + id < 0 || i + id >= n) {
        complete = false;
        break;
      }
      s.frames.push_back(files[i + id]);
    }
    if (complete) {
      out.samples.push_back(std::move(s));
    } else {
      ++out.skipped_missing_neighbours;
    }
  }
  return out;
}

}  // namespace scat::train
