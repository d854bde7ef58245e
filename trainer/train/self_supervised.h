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
#include "trainer/data/dataset.h"

namespace scat::train {

struct SelfSupervisedOutput {
  loss::LossOutput loss;
  std::vector<torch::Tensor> disparities;
  std::vector<torch::Tensor> transforms;  // per source, (B, 4, 4)
};

// inputs: (B, F, 3, H, W) on the networks' device; frame_ids[0] == 0. The network inputs
// are made `format`-contiguous (ChannelsLast for NHWC networks).
//
// stereo_warmup (train.stereo_warmup_steps; needs the stereo frame): the depth network learns
// from the stereo source alone (the loss's per-pixel minimum over the stereo source and its
// identity), and the temporal sources form a second loss against the *detached* depth, which
// trains only the pose network. The baseline then sets the depth scale and the pose network
// learns motion in it; from scratch, the joint minimum otherwise settles on the scale of the
// pose network's first, near-zero translations and leaves the stereo source unused.
// loss.total is the sum of the two; loss.scales describe the stereo term.
SelfSupervisedOutput SelfSupervisedForward(DepthNet& depth, PoseNet& pose, const torch::Tensor& inputs,
                                           const Batch& batch, const std::vector<int>& frame_ids,
                                           const loss::MonodepthLossOptions& options,
                                           torch::MemoryFormat format = torch::MemoryFormat::Contiguous,
                                           bool stereo_warmup = false);

// The pose network's target → source transform for a temporal source with frame id
// `frame_id` (≠ 0): pose(source, target) inverted when frame_id < 0, else pose(target,
// source) (Monodepth2's ordering). (B, 4, 4).
torch::Tensor PoseTransform(PoseNet& pose, const torch::Tensor& target_in, const torch::Tensor& source_in, int frame_id);

// θ: the depth network's parameters, then the pose network's (none when `pose` is empty).
std::vector<torch::Tensor> NetworkParameters(const DepthNet& depth, const PoseNet& pose);

// Makes every 4-D parameter and buffer of `module` channels-last (in place).
void ToChannelsLast(torch::nn::Module& module);

}  // namespace scat::train
