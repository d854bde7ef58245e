// The Monodepth2 baseline step: SelfSupervisedForward on the jittered frames, backward, Adam.
#include <torch/torch.h>

#include <chrono>

#include "trainer/train/mode.h"
#include "trainer/train/optimizer_state.h"
#include "trainer/train/self_supervised.h"

namespace scat::train {
namespace {

class BaselineMode : public TrainingMode {
 public:
  explicit BaselineMode(ModeContext c)
      : c_(std::move(c)),
        name_(c_.config.mode),
        loss_options_(LossOptionsOf(c_.config)),
        compute_(NetworkComputeOf(c_.config)),
        params_(NetworkParameters(c_.depth, c_.pose)),
        adam_(params_, torch::optim::AdamOptions(c_.config.learning_rate)) {
    if (c_.config.channels_last) {
      ToChannelsLast(*c_.depth);
      if (c_.pose) ToChannelsLast(*c_.pose);
    }
  }

  std::string name() const override { return name_; }

  StatusOr<StepStats> Step(const Batch& batch) override {
    StepStats stats;
    try {
      const bool depth_frozen = steps_ < c_.config.freeze_depth_steps;
      PrepareDepthNetwork(c_.depth, c_.config, depth_frozen);
      if (c_.pose) c_.pose->train();
      auto t0 = std::chrono::steady_clock::now();
      const bool stereo_warmup = steps_ < c_.config.stereo_warmup_steps;
      auto out = SelfSupervisedForward(c_.depth, c_.pose, batch.frames_aug, batch, c_.frame_ids, loss_options_, compute_,
                                       stereo_warmup);
      stats.forward_s = SecondsSince(t0);
      // Over all ranks, so that every rank skips a non-finite step together.
      ASSIGN_OR_RETURN(stats.loss, MeanOverRanks(c_, out.loss.total.item<double>()));
      if (!std::isfinite(stats.loss)) return FailedPreconditionError("the loss is not finite; step skipped");
      auto t1 = std::chrono::steady_clock::now();
      adam_.zero_grad();
      auto overlapped = StartOverlappedAveraging(c_, params_, depth_frozen);
      out.loss.total.backward();
      stats.backward_s = SecondsSince(t1);
      auto t2 = std::chrono::steady_clock::now();
      if (depth_frozen) DropGradients(*c_.depth);
      RETURN_IF_ERROR(FinishAveraging(c_, params_, overlapped.get()));
      adam_.step();
      ++steps_;
      stats.optimizer_s = SecondsSince(t2);
      if (c_.config.freeze_depth_steps > 0) stats.extra["depth_frozen"] = depth_frozen ? 1.0 : 0.0;
      if (c_.config.stereo_warmup_steps > 0) stats.extra["stereo_warmup"] = stereo_warmup ? 1.0 : 0.0;
      for (size_t s = 0; s < out.loss.scales.size(); ++s) {
        stats.extra["identity_fraction_" + std::to_string(s)] = out.loss.scales[s].identity_fraction;
      }
    } catch (const c10::Error& e) {
      return InternalError(std::string("training step failed: ") + e.what_without_backtrace());
    }
    return stats;
  }

  void SetLearningRate(double lr) override { train::SetLearningRate(&adam_, lr); }
  void CollectState(NamedTensors* out) const override { CollectAdamAndSteps(adam_, "baseline.step", steps_, out); }
  Status LoadState(const NamedTensors& in) override { return LoadAdamAndSteps(&adam_, "baseline.step", in, &steps_); }

 private:
  ModeContext c_;
  std::string name_;  // baseline, or da (the same step on corrupted inputs)
  loss::MonodepthLossOptions loss_options_;
  NetworkCompute compute_;  // layout and precision of the networks
  std::vector<torch::Tensor> params_;  // depth and pose networks
  torch::optim::Adam adam_;
  int64_t steps_ = 0;  // steps taken by this mode (train.freeze_depth_steps, train.stereo_warmup_steps)
};

}  // namespace

void PrepareDepthNetwork(DepthNet& depth, const TrainConfig& config, bool frozen) {
  depth->train(!frozen);
  if (frozen || !config.freeze_batchnorm) return;
  for (const auto& m : depth->modules(/*include_self=*/false)) {
    if (m->as<torch::nn::BatchNorm2d>() != nullptr) m->eval();
  }
}

loss::MonodepthLossOptions LossOptionsOf(const TrainConfig& c) {
  loss::MonodepthLossOptions o;
  o.num_scales = c.num_scales;
  o.automask = c.automask;
  o.identity_noise = c.identity_noise;
  o.smoothness_weight = c.smoothness_weight;
  o.min_depth = c.min_depth;
  o.max_depth = c.max_depth;
  return o;
}

StatusOr<std::unique_ptr<TrainingMode>> MakeTrainingMode(ModeContext context) {
  const std::string& mode = context.config.mode;
  if (mode == "baseline" || mode == "da") return std::unique_ptr<TrainingMode>(new BaselineMode(std::move(context)));
  if (mode == "ada" || mode == "scat") return MakeAdversarialMode(std::move(context));
  if (mode == "supervised") return MakeSupervisedMode(std::move(context));
  return InvalidArgumentError("unknown training mode '" + context.config.mode + "'");
}

}  // namespace scat::train
