// Training frames from a video: undistort, crop, resize, drop standstill, write PNGs.
//
// ExtractVideoFrames decodes a video with cv::VideoCapture and writes the frames it keeps as
// <out>/000000.png, 000001.png, ... (consecutive, whatever was skipped in between) together
// with <out>/intrinsics.txt (WriteVideoIntrinsics: the pinhole camera of the frames as
// written), so the folder is a video source for the trainer as it is
// (`scat-train --set data.source=video --data <out>`).
//
// Per decoded frame: every_nth, then undistortion with the calibration (new camera matrix
// from cv::getOptimalNewCameraMatrix with alpha 0: only valid pixels, no black borders), the
// bottom crop (the car's hood), the resize, and the motion test against the last frame kept.
//
// The folder is a cache: <out>/extraction.json, written last, records the video (path, size,
// mtime), the options and the stats; a later call with the same video and options returns
// those stats without decoding. A new extraction first removes extraction.json, so an
// interrupted one is never taken for complete, and removes numbered frames left over from an
// earlier, longer one.
//
// Thread-safety: free function; concurrent extractions into one folder are not supported.
#pragma once

#include <optional>
#include <string>

#include "core/calib/chessboard.h"
#include "core/geometry/intrinsics.h"
#include "core/util/status.h"

namespace scat {

struct VideoFrameOptions {
  // The video camera's calibration; frames are undistorted with it. Its size must be the
  // video's or have the same aspect ratio (then K is scaled to the video's size; the
  // distortion coefficients, being in normalised coordinates, stay). Default: none.
  std::optional<CameraCalibration> calibration;
  // Without a calibration: the pinhole intrinsics of the frames as decoded (no undistortion),
  // normalised: fx, cx by the video width, fy, cy by its height (the trainer's convention).
  // One of calibration / intrinsics is required. Default: none.
  std::optional<NormalizedIntrinsics> intrinsics;
  // Fraction of rows cut off the bottom (the car's hood), in [0, 0.5). Default: 0.08.
  double crop_bottom_fraction = 0.08;
  // Size of the written frames; 0 x 0 keeps the cropped size, otherwise both must be set
  // (fx, cx scale by the width ratio, fy, cy by the height ratio). Default: 0 x 0.
  int width = 0;
  int height = 0;
  // A frame whose 64x36 grey thumbnail differs from the last kept frame's by less than this
  // mean absolute difference (grey levels, 0-255) is skipped as the car standing still;
  // 0 keeps every frame. Default: 2.0.
  double min_motion = 2.0;
  // Only every n-th decoded frame (the 1st, the (n+1)-th, ...) is considered. Default: 1.
  int every_nth = 1;
  // Stop after writing this many frames; 0 = the whole video. Default: 0.
  int max_frames = 0;
};

struct VideoFrameStats {
  int decoded = 0;             // frames decoded from the video
  int written = 0;             // frames written (000000.png ... )
  int skipped_static = 0;      // below min_motion
  int skipped_every_nth = 0;   // left out by every_nth
  double fps = 0;              // the container's frame rate (0 when it does not say)
  int video_width = 0;         // decoded frame size
  int video_height = 0;
  int width = 0;               // written frame size
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // intrinsics.txt: pixels of the written frames
  // Video width / calibration width: 1 when the calibration was made at the video's size;
  // otherwise its K was scaled (right only when it is the same camera at another resolution).
  double calibration_scale = 1;
  bool from_cache = false;     // true when an earlier extraction was reused, nothing decoded
};

// NOT_FOUND when the video is missing; INVALID_ARGUMENT for bad options (crop outside
// [0, 0.5), negative or half-given sizes, every_nth < 1, negative min_motion or max_frames,
// neither calibration nor intrinsics, a calibration of another aspect ratio), for a file
// OpenCV cannot open or decode a single frame of; INTERNAL when OpenCV throws; write errors
// from WriteFileAtomic.
StatusOr<VideoFrameStats> ExtractVideoFrames(const std::string& video_path, const std::string& out_folder,
                                             const VideoFrameOptions& options);

}  // namespace scat
