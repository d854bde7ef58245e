#include "trainer/train/self_supervised.h"

#include <torch/torch.h>

#include "core/geometry/pose.h"
#include "core/model/mixed_precision.h"

namespace scat::train {

NetworkCompute NetworkComputeOf(const TrainConfig& config) {
  NetworkCompute c;
  c.format = config.channels_last ? torch::MemoryFormat::ChannelsLast : torch::MemoryFormat::Contiguous;
  auto precision = TrainingPrecision(config);  // validated before (ValidateConfig)
  c.precision = precision.ok() ? *precision : Precision::kFloat32;
  c.device = torch::Device(config.device);
  return c;
}

std::vector<torch::Tensor> DepthForward(DepthNet& depth, const torch::Tensor& input, const NetworkCompute& compute) {
  std::vector<torch::Tensor> disparities;
  {
    MixedPrecisionScope scope(compute.precision, compute.device);
    disparities = depth->forward(input.contiguous(compute.format));
  }
  if (compute.precision != Precision::kFloat32) {
    for (auto& d : disparities) d = d.to(torch::kFloat);
  }
  return disparities;
}

SelfSupervisedOutput SelfSupervisedForward(DepthNet& depth, PoseNet& pose, const torch::Tensor& inputs,
                                           const Batch& batch, const std::vector<int>& frame_ids,
                                           const loss::MonodepthLossOptions& options, const NetworkCompute& compute,
                                           bool stereo_warmup, std::shared_ptr<const loss::LossShared> shared) {
  SelfSupervisedOutput out;
  auto target_in = inputs.select(1, 0).contiguous(compute.format);
  out.disparities = DepthForward(depth, target_in, compute);
  loss::LossInputs in, temporal;  // temporal: the warm-up's pose-only term
  in.target = batch.frames.select(1, 0);
  in.target_pyramid = batch.target_pyramid;
  in.K = batch.K;
  in.inv_K = batch.inv_K;
  temporal = in;
  for (size_t i = 1; i < frame_ids.size(); ++i) {
    auto source = batch.frames.select(1, static_cast<int64_t>(i));
    if (frame_ids[i] == kStereoFrameId) {  // fixed stereo transform, no pose network
      TORCH_CHECK(batch.stereo_T.defined(), "the stereo frame needs Batch::stereo_T");
      out.transforms.push_back(batch.stereo_T);
      in.sources.push_back(source);
      in.transforms.push_back(batch.stereo_T);
      continue;
    }
    auto source_in = inputs.select(1, static_cast<int64_t>(i)).contiguous(compute.format);
    out.transforms.push_back(PoseTransform(pose, target_in, source_in, frame_ids[i], compute));
    auto& term = stereo_warmup ? temporal : in;
    term.sources.push_back(source);
    term.transforms.push_back(out.transforms.back());
  }
  in.disparities = out.disparities;
  in.shared = std::move(shared);
  out.loss = loss::MonodepthLoss(in, options);
  if (stereo_warmup && !temporal.sources.empty()) {
    for (const auto& d : out.disparities) temporal.disparities.push_back(d.detach());
    loss::MonodepthLossOptions pose_only = options;
    pose_only.smoothness_weight = 0;  // no gradient through detached disparities: keep it out of the value too
    out.loss.total = out.loss.total + loss::MonodepthLoss(temporal, pose_only).total;
  }
  return out;
}

torch::Tensor PoseTransform(PoseNet& pose, const torch::Tensor& target_in, const torch::Tensor& source_in, int frame_id,
                            const NetworkCompute& compute) {
  const bool earlier = frame_id < 0;
  torch::Tensor axisangle, translation;
  {
    MixedPrecisionScope scope(compute.precision, compute.device);
    auto p = earlier ? pose->forward(source_in, target_in) : pose->forward(target_in, source_in);
    axisangle = p.axisangle;
    translation = p.translation;
  }
  if (compute.precision != Precision::kFloat32) {
    axisangle = axisangle.to(torch::kFloat);
    translation = translation.to(torch::kFloat);
  }
  return TransformFromParameters(axisangle, translation, /*invert=*/earlier);
}

std::vector<torch::Tensor> NetworkParameters(const DepthNet& depth, const PoseNet& pose) {
  auto params = depth->parameters();
  if (!pose) return params;
  for (auto& p : pose->parameters()) params.push_back(p);
  return params;
}

void ToChannelsLast(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (auto& p : module.parameters()) {
    if (p.dim() == 4) p.set_data(p.contiguous(torch::MemoryFormat::ChannelsLast));
  }
}

}  // namespace scat::train
