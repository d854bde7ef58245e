// The `supervised` mode: depth only, against the target's exact depth (TinyCity's annotated
// PNGs; any KITTI-layout set with proj_depth/groundtruth). For each decoder scale the
// disparity is upsampled to full resolution, turned into depth (DispToDepth with
// model.min_depth/max_depth) and compared with loss::ScaleInvariantLogLoss (λ =
// loss.silog_lambda); the loss is the mean over scales. Adam over the depth network only: the
// trainer builds no pose network for this mode (TrainsPoseNetwork), so its checkpoints hold
// none and a later self-supervised stage starts one fresh.
//
// It exists to give the from-scratch default model a depth prior fast on synthetic data
// before self-supervised fine-tuning on real frames (scripts/train-default.sh).
#include <torch/torch.h>

#include "core/loss/depth_supervision.h"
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
        format_(c_.config.channels_last ? torch::MemoryFormat::ChannelsLast : torch::MemoryFormat::Contiguous),
        adam_(c_.depth->parameters(), torch::optim::AdamOptions(c_.config.learning_rate)) {
    if (c_.config.channels_last) ToChannelsLast(*c_.depth);
  }

  std::string name() const override { return "supervised"; }

  StatusOr<StepStats> Step(const Batch& batch) override {
    if (!batch.depth_gt.defined()) return FailedPreconditionError("supervised mode needs depth ground truth in the batch");
    StepStats stats;
    try {
      PrepareDepthNetwork(c_.depth, c_.config, /*frozen=*/false);
      const auto t0 = std::chrono::steady_clock::now();
      const auto disparities = c_.depth->forward(batch.frames_aug.select(1, 0).contiguous(format_));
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
        stats.extra["silog_" + std::to_string(s)] = l.item<double>();
        total = total + l;
      }
      total = total / static_cast<double>(scales);
      stats.loss = total.item<double>();
      stats.forward_s = SecondsSince(t0);
      if (!std::isfinite(stats.loss)) return FailedPreconditionError("the loss is not finite; step skipped");
      const auto t1 = std::chrono::steady_clock::now();
      adam_.zero_grad();
      total.backward();
      stats.backward_s = SecondsSince(t1);
      const auto t2 = std::chrono::steady_clock::now();
      adam_.step();
      stats.optimizer_s = SecondsSince(t2);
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
  torch::MemoryFormat format_;
  torch::optim::Adam adam_;
};

}  // namespace

StatusOr<std::unique_ptr<TrainingMode>> MakeSupervisedMode(ModeContext context) {
  return std::unique_ptr<TrainingMode>(new SupervisedMode(std::move(context)));
}

}  // namespace scat::train
