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
SelfSupervisedOutput SelfSupervisedForward(DepthNet& depth, PoseNet& pose, const torch::Tensor& inputs,
                                           const Batch& batch, const std::vector<int>& frame_ids,
                                           const loss::MonodepthLossOptions& options,
                                           torch::MemoryFormat format = torch::MemoryFormat::Contiguous);

// θ: the depth network's parameters, then the pose network's.
std::vector<torch::Tensor> NetworkParameters(const DepthNet& depth, const PoseNet& pose);

// Makes every 4-D parameter and buffer of `module` channels-last (in place).
void ToChannelsLast(torch::nn::Module& module);

}  // namespace scat::train
