// The Monodepth2 baseline step: SelfSupervisedForward on the jittered frames, backward, Adam.
#include <torch/torch.h>

#include <chrono>

#include "trainer/train/mode.h"
#include "trainer/train/optimizer_state.h"
#include "trainer/train/self_supervised.h"

namespace scat::train {
namespace {

double Since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::vector<torch::Tensor> Parameters(const DepthNet& depth, const PoseNet& pose) {
  auto params = depth->parameters();
  for (auto& p : pose->parameters()) params.push_back(p);
  return params;
}

class BaselineMode : public TrainingMode {
 public:
  explicit BaselineMode(ModeContext c)
      : c_(std::move(c)),
        loss_options_(LossOptionsOf(c_.config)),
        format_(c_.config.channels_last ? torch::MemoryFormat::ChannelsLast : torch::MemoryFormat::Contiguous),
        adam_(Parameters(c_.depth, c_.pose), torch::optim::AdamOptions(c_.config.learning_rate)) {
    if (c_.config.channels_last) {
      ToChannelsLast(*c_.depth);
      ToChannelsLast(*c_.pose);
    }
  }

  std::string name() const override { return "baseline"; }

  StatusOr<StepStats> Step(const Batch& batch) override {
    StepStats stats;
    try {
      c_.depth->train();
      c_.pose->train();
      auto t0 = std::chrono::steady_clock::now();
      auto out = SelfSupervisedForward(c_.depth, c_.pose, batch.frames_aug, batch, c_.frame_ids, loss_options_, format_);
      stats.forward_s = Since(t0);
      stats.loss = out.loss.total.item<double>();
      if (!std::isfinite(stats.loss)) return FailedPreconditionError("the loss is not finite; step skipped");
      auto t1 = std::chrono::steady_clock::now();
      adam_.zero_grad();
      out.loss.total.backward();
      stats.backward_s = Since(t1);
      auto t2 = std::chrono::steady_clock::now();
      adam_.step();
      stats.optimizer_s = Since(t2);
      for (size_t s = 0; s < out.loss.scales.size(); ++s) {
        stats.extra["identity_fraction_" + std::to_string(s)] = out.loss.scales[s].identity_fraction;
      }
    } catch (const c10::Error& e) {
      return InternalError(std::string("training step failed: ") + e.what_without_backtrace());
    }
    return stats;
  }

  void SetLearningRate(double lr) override { train::SetLearningRate(&adam_, lr); }
  void CollectState(NamedTensors* out) const override { CollectAdamState(adam_, "adam", out); }
  Status LoadState(const NamedTensors& in) override { return LoadAdamState(&adam_, "adam", in); }

 private:
  ModeContext c_;
  loss::MonodepthLossOptions loss_options_;
  torch::MemoryFormat format_;
  torch::optim::Adam adam_;
};

}  // namespace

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
  if (context.config.mode == "baseline") return std::unique_ptr<TrainingMode>(new BaselineMode(std::move(context)));
  return InvalidArgumentError("unknown training mode '" + context.config.mode + "'");
}

}  // namespace scat::train
