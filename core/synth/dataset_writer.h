// Writes a TinyCity dataset: N procedurally generated drives in the KITTI raw layout, with
// exact depth as KITTI annotated ground truth, camera poses, calibration and Monodepth2
// split files (layout in docs/tinycity.md and core/kitti/layout.h):
//
//   DIR/<date>/calib_cam_to_cam.txt, calib_velo_to_cam.txt
//   DIR/<date>/<date>_drive_<nnnn>_sync/image_02/data/%010d.png          (8-bit RGB)
//   DIR/<date>/<date>_drive_<nnnn>_sync/image_02/timestamps.txt          (10 Hz)
//   DIR/<date>/<date>_drive_<nnnn>_sync/image_03/...                      (right camera, --stereo)
//   DIR/<date>/<date>_drive_<nnnn>_sync/proj_depth/groundtruth/image_02/%010d.png
//   DIR/<date>/<date>_drive_<nnnn>_sync/proj_depth/groundtruth/image_03/%010d.png (--stereo)
//   DIR/<date>/<date>_drive_<nnnn>_sync/poses.txt                        (3x4 cam-to-world)
//   DIR/<date>/<date>_drive_<nnnn>_sync/scene.json                       (generator record)
//   DIR/splits/{train,val,test}_files.txt
//
// Sequence i (drive i+1) is generated from a seed derived from (seed, i) alone, so the same
// seed gives byte-identical files whatever the thread count, and more sequences extend a
// dataset without changing the earlier ones.
//
// Thread-safety: WriteTinyCity may run concurrently for different output folders.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/kitti/split.h"
#include "core/synth/scene.h"
#include "core/util/status.h"

namespace scat::synth {

struct TinyCityOptions {
  // Dataset root, created when missing. Default: empty (required).
  std::string output;
  // Number of sequences (drives). Default: 4.
  int sequences = 4;
  // Frames per sequence; at least 3 (training samples need both neighbours). Default: 100.
  int frames = 100;
  // Master seed. Default: 0.
  uint64_t seed = 0;
  // The <date> folder. Default: "2000_01_01" (plainly not a real KITTI date).
  std::string date = "2000_01_01";
  // Per-sequence scene parameters; `frames` is overwritten by the field above. Default:
  // SceneOptions{} (640x192, Monodepth2's KITTI intrinsics).
  SceneOptions scene;
  // Worker threads, each rendering and encoding whole frames; 0 = all hardware threads.
  // Default: 0.
  int threads = 0;
  // Also render the right camera of a KITTI stereo pair (image_03 and its depth), 0.54 m to
  // the right of image_02 with the same intrinsics; doubles the rendering time. Default: true.
  bool stereo = true;
  // Sides listed in the train and val split files: "l", or "lr" for both cameras (as
  // Monodepth2's own KITTI splits do; needs `stereo`). Test lines are always "l", the Eigen
  // convention. Default: "l".
  std::string split_sides = "l";
  // Share of sequences held out for testing (at least one when there are two or more).
  // Default: 0.2.
  double test_fraction = 0.2;
  // Share held out for validation (at least one when three or more remain besides test;
  // otherwise validation takes every 10th frame of the training sequences). Default: 0.1.
  double val_fraction = 0.1;
};

struct TinyCitySummary {
  std::vector<std::string> folders;  // "<date>/<drive folder>" per sequence
  std::vector<kitti::SplitEntry> train, val, test;
  int frames_written = 0;
  int images_written = 0;     // colour images: frames, or 2 x frames with stereo
  double render_seconds = 0;  // wall time spent rendering + encoding + writing frames
};

// The seed of sequence `index` under master seed `seed`.
uint64_t SequenceSeed(uint64_t seed, int index);

// The split of `sequences` drives of `frames` frames each into train/val/test lines.
void MakeSplits(const TinyCityOptions& options, const std::vector<std::string>& folders, TinyCitySummary* out);

StatusOr<TinyCitySummary> WriteTinyCity(const TinyCityOptions& options);

}  // namespace scat::synth
