// The self-supervised forward pass every training mode shares:
//
//   disparities = DepthNet(inputs[:, 0]);  for each source i (frame id o):
//   pose from [inputs_o, inputs_0] when o < 0 (inverted transform) else [inputs_0, inputs_o],
//   or Batch::stereo_T for the stereo frame (kStereoFrameId, Monodepth2's "s");
//   loss = MonodepthLoss(clean target, clean sources, those disparities and transforms).
//
// `inputs` are what the networks see (jittered, or adversarially perturbed in SCAT); the
// loss always compares the batch's clean frames (REFERENCE §1, "targets stay clean").
//
// Thread-safety: as the networks (one training thread).
#pragma once

#include <torch/types.h>

#include <vector>

#include "core/loss/monodepth_loss.h"
#include "core/model/depth_net.h"
#include "core/model/precision.h"
#include "trainer/data/dataset.h"
#include "trainer/train/config.h"

namespace scat::train {

// How the networks run in a training step: their inputs' memory layout (ChannelsLast for
// NHWC networks, train.channels_last) and their arithmetic (train.precision: kBFloat16 runs
// each network forward under a MixedPrecisionScope and casts its outputs back to float32, so
// the losses, geometry and optimiser never see bfloat16).
struct NetworkCompute {
  torch::MemoryFormat format = torch::MemoryFormat::Contiguous;
  Precision precision = Precision::kFloat32;
  torch::Device device = torch::kCPU;
};

// From a validated configuration (train.channels_last, train.precision, train.device).
NetworkCompute NetworkComputeOf(const TrainConfig& config);

// The depth network's disparities (float32, one per scale) for `input` (B, 3, H, W).
std::vector<torch::Tensor> DepthForward(DepthNet& depth, const torch::Tensor& input, const NetworkCompute& compute);

struct SelfSupervisedOutput {
  loss::LossOutput loss;
  std::vector<torch::Tensor> disparities;
  std::vector<torch::Tensor> transforms;  // per source, (B, 4, 4)
};

// inputs: (B, F, 3, H, W) on the networks' device; frame_ids[0] == 0. The networks run as
// `compute` says.
//
// stereo_warmup (train.stereo_warmup_steps; needs the stereo frame): the depth network learns
// from the stereo source alone (the loss's per-pixel minimum over the stereo source and its
// identity), and the temporal sources form a second loss against the *detached* depth, which
// trains only the pose network. The baseline then sets the depth scale and the pose network
// learns motion in it; from scratch, the joint minimum otherwise settles on the scale of the
// pose network's first, near-zero translations and leaves the stereo source unused.
// loss.total is the sum of the two; loss.scales describe the stereo term.
//
// shared: loss.shared of an earlier call on the same batch with the same frame ids and
// stereo_warmup (SCAT's clean branch, for its adversarial branch): the target statistics,
// identity errors and camera rays are then not computed again (monodepth_loss.h).
SelfSupervisedOutput SelfSupervisedForward(DepthNet& depth, PoseNet& pose, const torch::Tensor& inputs,
                                           const Batch& batch, const std::vector<int>& frame_ids,
                                           const loss::MonodepthLossOptions& options,
                                           const NetworkCompute& compute = {}, bool stereo_warmup = false,
                                           std::shared_ptr<const loss::LossShared> shared = nullptr);

// The pose network's target → source transform for a temporal source with frame id
// `frame_id` (≠ 0): pose(source, target) inverted when frame_id < 0, else pose(target,
// source) (Monodepth2's ordering). (B, 4, 4), float32. The inputs are already in
// `compute.format`.
torch::Tensor PoseTransform(PoseNet& pose, const torch::Tensor& target_in, const torch::Tensor& source_in, int frame_id,
                            const NetworkCompute& compute = {});

// θ: the depth network's parameters, then the pose network's (none when `pose` is empty).
std::vector<torch::Tensor> NetworkParameters(const DepthNet& depth, const PoseNet& pose);

// Makes every 4-D parameter and buffer of `module` channels-last (in place).
void ToChannelsLast(torch::nn::Module& module);

}  // namespace scat::train
