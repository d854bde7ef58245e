// MonoDataset: SampleRefs → training tensors, as Monodepth2's loader makes them.
//
// For each sample: every frame is read (limits checked from the header), converted to RGB and
// resized to the training size with Pillow's Lanczos filter (core/corrupt ResizeLanczos, the
// filter Monodepth2's loader uses); the target's pyramid is made scale by scale from the
// previous one with the same filter. Augmentation (augment.h) is drawn from
// (seed, epoch, index). A flip mirrors cx (cx' = 1 − cx, normalised) so that non-centred
// calibrations stay right. Decoded, resized frames are kept in a FrameCache (frame_cache.h)
// up to DatasetOptions::frame_cache_bytes; copies of a MonoDataset share it.
//
// Thread-safety: Get() is const and may run concurrently (the data loader's workers do).
#pragma once

#include <torch/types.h>

#include <memory>
#include <string>
#include <vector>

#include "core/util/status.h"
#include "trainer/data/augment.h"
#include "trainer/data/frame_cache.h"
#include "trainer/data/samples.h"

namespace scat::train {

// Offline corruption augmentation (training mode `da`): with `probability`, a sample's
// network inputs are corrupted with one corruption and severity drawn uniformly from the
// lists, the same corruption and severity on every frame of the sample (each frame with its
// own noise seed), applied after the colour jitter at the training size. The clean frames
// (the loss targets) are never corrupted.
struct InputCorruption {
  // KITTI-C names (core/corrupt). Default: empty (off).
  std::vector<std::string> names;
  // Severities 1-5. Default: all five.
  std::vector<int> severities = {1, 2, 3, 4, 5};
  // Share of samples corrupted. Default: 1.0 (every sample).
  double probability = 1.0;
};

struct DatasetOptions {
  // Training size, multiples of 32. Defaults: 640 x 192 (the reference).
  int width = 640;
  int height = 192;
  // Pyramid levels of the target for the loss (scale 0 included). Default: 4.
  int num_scales = 4;
  // Apply augmentation (training) or not (validation). Default: true.
  bool augment = true;
  // Default: Monodepth2's (see AugmentOptions).
  AugmentOptions augment_options;
  // Seed of the augmentation draws. Default: 0.
  uint64_t seed = 0;
  // Default: off.
  InputCorruption corruption;
  // Read the target's annotated depth into Sample::depth_gt (supervised training). Default:
  // false.
  bool load_depth_gt = false;
  // Put the exact target → source transforms (SampleRef::source_transforms) into
  // Sample::source_T (pose supervision). Default: false.
  bool load_poses = false;
  // Memory for decoded, resized frames (frame_cache.h); 0 decodes every frame every time.
  // Default: 1 GiB (about 11,000 frames at 320x96, 2,800 at 640x192).
  size_t frame_cache_bytes = size_t{1} << 30;
};

struct Sample {
  torch::Tensor frames;      // (F, 3, H, W) float RGB [0, 1], frame-id order, un-jittered
  torch::Tensor frames_aug;  // (F, 3, H, W) the networks' input (jittered when drawn)
  std::vector<torch::Tensor> target_pyramid;  // (3, H/2^s, W/2^s), s = 0..num_scales−1
  torch::Tensor K;           // (4, 4) at H x W, after any flip
  torch::Tensor depth_gt;    // (1, H, W) metres, 0 = none (nearest resize, flipped); load_depth_gt only
  // (4, 4) target → stereo partner, translation x = SampleRef::stereo_tx (negated by a flip,
  // which swaps the cameras' sides); undefined without the stereo frame.
  torch::Tensor stereo_T;
  // (S, 4, 4) exact target → source transforms in metres, one per source frame in frame-id
  // order; a flip mirrors them (M·T·M, M = diag(−1, 1, 1, 1)). load_poses only.
  torch::Tensor source_T;
};

struct Batch {
  torch::Tensor frames, frames_aug;           // (B, F, 3, H, W)
  std::vector<torch::Tensor> target_pyramid;  // (B, 3, H/2^s, W/2^s)
  torch::Tensor K, inv_K;                     // (B, 4, 4)
  torch::Tensor depth_gt;                     // (B, 1, H, W) when the samples have it
  torch::Tensor stereo_T;                     // (B, 4, 4) when the samples have a stereo frame
  torch::Tensor source_T;                     // (B, S, 4, 4) when the samples have exact poses
  // A batch of the auxiliary self-supervised source (data.aux_root) that the trainer hands the
  // mode with this one; empty without it.
  std::shared_ptr<Batch> aux;
  int64_t size() const { return frames.size(0); }
  // A copy on `device` (non-blocking where the backend allows).
  Batch To(const torch::Device& device) const;
};

class MonoDataset {
 public:
  MonoDataset(SampleList samples, DatasetOptions options);

  size_t size() const { return samples_.samples.size(); }
  const SampleList& samples() const { return samples_; }
  const DatasetOptions& options() const { return options_; }

  // Errors of ReadImage naming the file (NOT_FOUND, INVALID_ARGUMENT for undecodable).
  StatusOr<Sample> Get(size_t index, int64_t epoch) const;

  const FrameCache& frame_cache() const { return *cache_; }

 private:
  SampleList samples_;
  DatasetOptions options_;
  std::shared_ptr<FrameCache> cache_;
};

// Stacks samples; INVALID_ARGUMENT when empty.
StatusOr<Batch> Collate(const std::vector<Sample>& samples);

}  // namespace scat::train
