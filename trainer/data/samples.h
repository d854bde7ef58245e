// Where training samples come from: lists of frame files with their camera intrinsics.
//
// A sample is a target frame plus its neighbours at fixed offsets (Monodepth2's frame ids,
// default [0, −1, +1]). Two sources:
//  - KITTI raw layout (real KITTI, TinyCity): split-file entries `<date>/<drive> <frame> <l|r>`;
//    intrinsics from P_rect_02 / P_rect_03 of `<date>/calib_cam_to_cam.txt`, normalised by
//    S_rect (so they scale to any training size).
//  - A user's own camera: a folder of video frames (sorted by file name) and an intrinsics
//    file (see ReadVideoIntrinsics).
// Samples whose neighbours are missing are left out and counted.
//
// Thread-safety: pure functions (they read the file system).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "core/geometry/intrinsics.h"
#include "core/kitti/calib.h"
#include "core/kitti/split.h"
#include "core/util/status.h"

namespace scat::train {

struct SampleRef {
  // Image files in frame-id order: [0] is the target, then one per non-zero offset.
  std::vector<std::string> frames;
  // Normalised intrinsics of the camera that took them.
  NormalizedIntrinsics intrinsics;
  // Where it came from, for logs and errors ("<folder> <frame> <side>" or the file name).
  std::string label;
  // The target's annotated depth (uint16 PNG, kitti::DepthGtPath) for the KITTI layout,
  // whether or not the file exists; empty for a video folder. Read only by supervised
  // training (DatasetOptions::load_depth_gt).
  std::string depth_gt;
  // With the stereo frame (kStereoFrameId): x of the target camera → other camera translation
  // before any flip (−baseline for a left target, +baseline for a right one). Default: 0.
  double stereo_tx = 0;
  // With the stereo frame: the cameras' distance in metres from the calibration's P_rect
  // (KITTI 2011_09_26: 0.533). Default: 0.
  double stereo_baseline_m = 0;
  // Exact target → source transforms in metres, one per entry of `frames` after the target, in
  // the pose network's convention (a point in the target camera's coordinates to the source
  // camera's: inv(pose_source) · pose_target), when the drive has a poses.txt (TinyCity; the
  // right camera's poses are the left camera's moved by the calibrated baseline); empty
  // otherwise. The stereo source's entry is the fixed stereo transform in metres. Read only by
  // pose supervision (DatasetOptions::load_poses).
  std::vector<kitti::Mat34> source_transforms;
};

struct SampleList {
  std::vector<SampleRef> samples;
  // Entries dropped because a neighbour frame file does not exist.
  int skipped_missing_neighbours = 0;
};

// Monodepth2 frame ids [0, −1, +1]; the first must be 0.
std::vector<int> DefaultFrameIds();

// The frame id of the stereo partner (Monodepth2's "s"): the other camera's image of the
// target's time step, related to the target by a fixed translation along x (no pose network).
// KITTI layout only.
constexpr int kStereoFrameId = std::numeric_limits<int>::max();

// Whether `frame_ids` names the stereo frame.
bool HasStereoFrame(const std::vector<int>& frame_ids);

// Whether `frame_ids` names a temporal source (an offset other than 0), the frames whose
// relative pose the pose network predicts.
bool HasTemporalSource(const std::vector<int>& frame_ids);

// Monodepth2's stereo transform: the baseline in the network's depth units. Its 0.1 for
// KITTI's 0.54 m makes one unit 5.4 m (Monodepth2's STEREO_SCALE_FACTOR).
constexpr double kDefaultStereoBaseline = 0.1;

// INVALID_ARGUMENT when frame_ids is empty or does not start with 0, NOT_FOUND when a
// calibration file or a target frame is missing (naming it). With kStereoFrameId in
// frame_ids, the other camera's frame of the same time is a source (missing: skipped and
// counted, like a missing neighbour) with SampleRef::stereo_tx = ∓stereo_baseline. A drive
// folder with a poses.txt gives SampleRef::source_transforms (INVALID_ARGUMENT when it does
// not parse or has fewer lines than the drive's frames that the samples use).
StatusOr<SampleList> KittiSamples(const std::string& root, const std::vector<kitti::SplitEntry>& entries,
                                  const std::vector<int>& frame_ids,
                                  double stereo_baseline = kDefaultStereoBaseline);

// Intrinsics file of a video folder: one line `fx fy cx cy width height` in pixels of the
// frames as stored (blank lines and lines starting with '#' ignored). INVALID_ARGUMENT
// otherwise.
StatusOr<NormalizedIntrinsics> ReadVideoIntrinsics(const std::string& path);

// Every frame of `folder` (PNG/JPEG, sorted by name) whose neighbours exist, with the
// intrinsics of `intrinsics_path`. A folder without images whose subfolders hold them (one
// drive each, as several scat-video-frames outputs side by side) gives every subfolder's
// samples, subfolders in name order, each with its own `intrinsics.txt` (or `intrinsics_path`
// when it has none); neighbours never cross from one subfolder to the next. NOT_FOUND when
// neither has images, INVALID_ARGUMENT for kStereoFrameId (one camera).
StatusOr<SampleList> VideoFolderSamples(const std::string& folder, const std::string& intrinsics_path,
                                        const std::vector<int>& frame_ids);

}  // namespace scat::train
