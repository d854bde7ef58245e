// The `supervised` mode: depth against the target's exact depth (TinyCity's annotated PNGs;
// any KITTI-layout set with proj_depth/groundtruth) and, with loss.pose_weight > 0, the pose
// network against the exact poses (TinyCity's poses.txt). For each decoder scale the
// disparity is upsampled to full resolution, turned into depth (DispToDepth with
// model.min_depth/max_depth) and compared with loss::ScaleInvariantLogLoss (λ =
// loss.silog_lambda); the depth loss is the mean over scales. The pose loss
// (loss::PoseSupervisionLoss) is the mean over the temporal sources, times loss.pose_weight.
// One Adam over both networks. Without loss.pose_weight the trainer builds no pose network
// (TrainsPoseNetwork), so the checkpoints hold none and a later self-supervised stage starts
// one fresh; with it, they hold the pre-trained one. While the depth network is frozen
// (train.freeze_depth_steps) its forward pass and loss are skipped: the step trains the pose
// network alone.
//
// With data.aux_root the trainer hands every batch an auxiliary batch of real video
// (Batch::aux), and the step adds loss.aux_weight times its Monodepth2 loss
// (SelfSupervisedForward with the pose network): synthetic depth and real photometric
// consistency in one objective, so the real images shape the features while the exact depth
// keeps objects and scale where a self-supervised stage alone lets them go.
//
// It exists to give the default model a depth prior, and its pose network a motion prior,
// fast on synthetic data before self-supervised training on real video.
#include <torch/torch.h>

#include "core/loss/depth_supervision.h"
#include "core/loss/pose_supervision.h"
#include "core/model/disp_to_depth.h"
#include "trainer/train/mode.h"
#include "trainer/train/optimizer_state.h"
#include "trainer/train/self_supervised.h"

namespace scat::train {
namespace {

namespace F = torch::nn::functional;

class SupervisedMode : public TrainingMode {
 public:
  explicit SupervisedMode(ModeContext c)
      : c_(std::move(c)),
        compute_(NetworkComputeOf(c_.config)),
        pose_(c_.config.pose_weight > 0 || !c_.config.aux_root.empty() ? c_.pose : PoseNet(nullptr)),
        aux_options_(LossOptionsOf(c_.config)),
        params_(NetworkParameters(c_.depth, pose_)),
        adam_(params_, torch::optim::AdamOptions(c_.config.learning_rate)) {
    if (c_.config.channels_last) {
      ToChannelsLast(*c_.depth);
      if (pose_) ToChannelsLast(*pose_);
    }
  }

  std::string name() const override { return "supervised"; }

  StatusOr<StepStats> Step(const Batch& batch) override {
    const bool depth_frozen = steps_ < c_.config.freeze_depth_steps;
    if (!depth_frozen && !batch.depth_gt.defined()) {
      return FailedPreconditionError("supervised mode needs depth ground truth in the batch");
    }
    if (c_.config.pose_weight > 0 && !batch.source_T.defined()) {
      return FailedPreconditionError("loss.pose_weight needs exact poses in the batch (poses.txt in each drive folder)");
    }
    StepStats stats;
    try {
      PrepareDepthNetwork(c_.depth, c_.config, depth_frozen);
      if (pose_) pose_->train();
      const auto t0 = std::chrono::steady_clock::now();
      torch::Tensor total = torch::zeros({}, batch.frames.options());
      if (!depth_frozen) total = total + DepthLoss(batch, &stats);
      if (c_.config.pose_weight > 0) total = total + c_.config.pose_weight * PoseLoss(batch, &stats);
      if (batch.aux && pose_) {
        auto aux = SelfSupervisedForward(c_.depth, pose_, batch.aux->frames_aug, *batch.aux, c_.frame_ids, aux_options_, compute_);
        stats.extra["aux_loss"] = aux.loss.total.item<double>();
        if (!aux.loss.scales.empty()) stats.extra["aux_identity_fraction_0"] = aux.loss.scales[0].identity_fraction;
        total = total + c_.config.aux_weight * aux.loss.total;
      }
      ASSIGN_OR_RETURN(stats.loss, MeanOverRanks(c_, total.item<double>()));
      stats.forward_s = SecondsSince(t0);
      if (!std::isfinite(stats.loss)) return FailedPreconditionError("the loss is not finite; step skipped");
      const auto t1 = std::chrono::steady_clock::now();
      adam_.zero_grad();
      auto overlapped = StartOverlappedAveraging(c_, params_, depth_frozen);
      total.backward();
      stats.backward_s = SecondsSince(t1);
      const auto t2 = std::chrono::steady_clock::now();
      if (depth_frozen) DropGradients(*c_.depth);
      RETURN_IF_ERROR(FinishAveraging(c_, params_, overlapped.get()));
      adam_.step();
      ++steps_;
      stats.optimizer_s = SecondsSince(t2);
      if (c_.config.freeze_depth_steps > 0) stats.extra["depth_frozen"] = depth_frozen ? 1.0 : 0.0;
    } catch (const c10::Error& e) {
      return InternalError(std::string("training step failed: ") + e.what_without_backtrace());
    }
    return stats;
  }

  void SetLearningRate(double lr) override { train::SetLearningRate(&adam_, lr); }
  void CollectState(NamedTensors* out) const override { CollectAdamAndSteps(adam_, "supervised.step", steps_, out); }
  Status LoadState(const NamedTensors& in) override { return LoadAdamAndSteps(&adam_, "supervised.step", in, &steps_); }

 private:
  // Mean over decoder scales of the scale-invariant log loss at full resolution.
  torch::Tensor DepthLoss(const Batch& batch, StepStats* stats) {
    const auto disparities = DepthForward(c_.depth, batch.frames_aug.select(1, 0), compute_);
    const int64_t H = batch.depth_gt.size(2), W = batch.depth_gt.size(3);
    torch::Tensor total = torch::zeros({}, batch.depth_gt.options());
    const int scales = std::min<int>(c_.config.num_scales, static_cast<int>(disparities.size()));
    for (int s = 0; s < scales; ++s) {
      auto disp = F::interpolate(disparities[s], F::InterpolateFuncOptions()
                                                     .size(std::vector<int64_t>{H, W})
                                                     .mode(torch::kBilinear)
                                                     .align_corners(false));
      auto depth = DispToDepth(disp, c_.config.min_depth, c_.config.max_depth).depth;
      auto l = loss::ScaleInvariantLogLoss(depth, batch.depth_gt, c_.config.silog_lambda);
      stats->extra["silog_" + std::to_string(s)] = l.item<double>();
      total = total + l;
    }
    return total / static_cast<double>(scales);
  }

  // Mean over the temporal sources of the exact-pose loss (the stereo source has no pose).
  torch::Tensor PoseLoss(const Batch& batch, StepStats* stats) {
    auto target_in = batch.frames_aug.select(1, 0).contiguous(compute_.format);
    torch::Tensor total = torch::zeros({}, batch.frames.options());
    double translation = 0, rotation = 0;
    int sources = 0;
    for (size_t i = 1; i < c_.frame_ids.size(); ++i) {
      if (c_.frame_ids[i] == kStereoFrameId) continue;
      auto source_in = batch.frames_aug.select(1, static_cast<int64_t>(i)).contiguous(compute_.format);
      auto T = PoseTransform(pose_, target_in, source_in, c_.frame_ids[i], compute_);
      auto terms = loss::PoseSupervisionLoss(T, batch.source_T.select(1, static_cast<int64_t>(i - 1)));
      total = total + terms.total;
      translation += terms.translation.item<double>();
      rotation += terms.rotation.item<double>();
      ++sources;
    }
    if (sources == 0) return total;
    stats->extra["pose_translation_m"] = translation / sources;
    stats->extra["pose_rotation"] = rotation / sources;
    return total / static_cast<double>(sources);
  }

  ModeContext c_;
  NetworkCompute compute_;  // layout and precision of the networks
  PoseNet pose_;  // the context's pose network with loss.pose_weight > 0 or data.aux_root, else empty
  loss::MonodepthLossOptions aux_options_;
  std::vector<torch::Tensor> params_;  // depth and (when trained) pose networks
  torch::optim::Adam adam_;
  int64_t steps_ = 0;  // steps taken by this mode (train.freeze_depth_steps)
};

}  // namespace

StatusOr<std::unique_ptr<TrainingMode>> MakeSupervisedMode(ModeContext context) {
  return std::unique_ptr<TrainingMode>(new SupervisedMode(std::move(context)));
}

}  // namespace scat::train
