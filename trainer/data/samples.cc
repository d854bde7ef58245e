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
#include "core/kitti/poses.h"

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

// [I | (x, 0, 0)]: a camera's coordinates → those of a camera x metres to its left.
kitti::Mat34 TranslationX(double x) { return {1, 0, 0, x, 0, 1, 0, 0, 0, 0, 1, 0}; }

// inv(pose_source) · pose_target of the left camera, moved to the right camera by
// right_offset (the right camera's pose is the left's · [I | (baseline, 0, 0)]).
kitti::Mat34 TargetToSource(const kitti::Mat34& target, const kitti::Mat34& source, double right_offset) {
  kitti::Mat34 t = kitti::Compose(kitti::InverseRigid(source), target);
  if (right_offset == 0) return t;
  return kitti::Compose(kitti::InverseRigid(TranslationX(right_offset)), kitti::Compose(t, TranslationX(right_offset)));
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
  // poses.txt by folder; an empty list when the folder has none.
  std::map<std::string, std::vector<kitti::Mat34>> poses_by_folder;
  auto poses_of = [&](const std::string& folder) -> StatusOr<const std::vector<kitti::Mat34>*> {
    auto it = poses_by_folder.find(folder);
    if (it == poses_by_folder.end()) {
      std::vector<kitti::Mat34> poses;
      const std::string path = kitti::PosesPath(root, folder);
      if (Exists(path)) {
        ASSIGN_OR_RETURN(poses, kitti::ReadPoses(path));
      }
      it = poses_by_folder.emplace(folder, std::move(poses)).first;
    }
    return &it->second;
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
      ASSIGN_OR_RETURN(const std::vector<kitti::Mat34>* poses, poses_of(e.folder));
      if (!poses->empty()) {
        double right_offset = 0;  // the right camera sits this far along the left camera's x
        if (e.side == 'r') {
          ASSIGN_OR_RETURN(const kitti::RectifiedCamera* left, camera_of(date, kitti::CameraOfSide('l')));
          right_offset = left->P_rect[3] / left->P_rect[0] - cam->P_rect[3] / cam->P_rect[0];
        }
        const int n = static_cast<int>(poses->size());
        for (size_t i = 1; i < frame_ids.size(); ++i) {
          const int id = frame_ids[i];
          if (id == kStereoFrameId) {
            s.source_transforms.push_back(TranslationX(e.side == 'l' ? -s.stereo_baseline_m : s.stereo_baseline_m));
            continue;
          }
          if (e.frame < 0 || e.frame >= n || e.frame + id < 0 || e.frame + id >= n) {
            return InvalidArgumentError(kitti::PosesPath(root, e.folder) + " has " + std::to_string(n) +
                                        " poses; sample '" + s.label + "' needs frames " + std::to_string(e.frame) +
                                        " and " + std::to_string(e.frame + id));
          }
          s.source_transforms.push_back(TargetToSource((*poses)[e.frame], (*poses)[e.frame + id], right_offset));
        }
      }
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

namespace {

// The PNG/JPEG files of `folder` sorted by name, and its subfolders sorted by name.
Status ListFolder(const std::string& folder, std::vector<std::string>* files, std::vector<std::string>* subfolders) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.is_regular_file() && HasImageExtension(entry.path().string())) files->push_back(entry.path().string());
    if (entry.is_directory()) subfolders->push_back(entry.path().string());
  }
  if (ec) return NotFoundError("cannot read video folder " + folder + ": " + ec.message());
  std::sort(files->begin(), files->end());
  std::sort(subfolders->begin(), subfolders->end());
  return Status::Ok();
}

// Samples of one drive's frames (sorted), appended to `out`.
void AppendVideoSamples(const std::vector<std::string>& files, const NormalizedIntrinsics& intrinsics,
                        const std::vector<int>& frame_ids, const std::string& label_prefix, SampleList* out) {
  const int n = static_cast<int>(files.size());
  for (int i = 0; i < n; ++i) {
    SampleRef s;
    s.intrinsics = intrinsics;
    s.label = label_prefix + fs::path(files[i]).filename().string();
    bool complete = true;
    for (int id : frame_ids) {
      if (i + id < 0 || i + id >= n) {
        complete = false;
        break;
      }
      s.frames.push_back(files[i + id]);
    }
    if (complete) {
      out->samples.push_back(std::move(s));
    } else {
      ++out->skipped_missing_neighbours;
    }
  }
}

}  // namespace

StatusOr<SampleList> VideoFolderSamples(const std::string& folder, const std::string& intrinsics_path,
                                        const std::vector<int>& frame_ids) {
  RETURN_IF_ERROR(CheckFrameIds(frame_ids));
  if (HasStereoFrame(frame_ids)) return InvalidArgumentError("a video folder has one camera: no stereo frame 's'");
  std::vector<std::string> files, subfolders;
  RETURN_IF_ERROR(ListFolder(folder, &files, &subfolders));
  SampleList out;
  if (files.empty()) {  // one drive per subfolder
    for (const auto& sub : subfolders) {
      std::vector<std::string> sub_files, ignored;
      RETURN_IF_ERROR(ListFolder(sub, &sub_files, &ignored));
      if (sub_files.empty()) continue;
      const std::string own = sub + "/intrinsics.txt";
      ASSIGN_OR_RETURN(auto intrinsics, ReadVideoIntrinsics(Exists(own) ? own : intrinsics_path));
      AppendVideoSamples(sub_files, intrinsics, frame_ids, fs::path(sub).filename().string() + "/", &out);
    }
    if (out.samples.empty() && out.skipped_missing_neighbours == 0) {
      return NotFoundError("no PNG/JPEG frames in " + folder + " or its subfolders");
    }
    return out;
  }
  ASSIGN_OR_RETURN(auto intrinsics, ReadVideoIntrinsics(intrinsics_path));
  AppendVideoSamples(files, intrinsics, frame_ids, "", &out);
  return out;
}

}  // namespace scat::train
