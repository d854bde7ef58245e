// TrainingMode: what one optimisation step does. The trainer owns the loop (data, schedule,
// checkpoints, validation); a mode owns its optimisers and any extra networks (the SCAT
// modes add an adversarial generator and its own optimiser), and says what of them goes into
// a checkpoint.
//
// Modes: "baseline" (Monodepth2: depth + pose, one Adam over both); "da" (the baseline step
// on inputs the dataset corrupted: the trainer turns on DatasetOptions::corruption); "ada" and
// "scat" (adversarial_mode.cc: a noise generator with its own Adam, two branches, gradient
// cosine every step, and for scat the CGS parts of REFERENCE §1); "supervised" (depth only,
// scale-invariant log loss against exact depth: the synthetic pre-training of the default
// model).
//
// Thread-safety: one training thread.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/checkpoint/named_tensors.h"
#include "core/loss/monodepth_loss.h"
#include "core/model/depth_net.h"
#include "core/util/status.h"
#include "trainer/data/dataset.h"
#include "trainer/train/config.h"
#include "trainer/train/distributed.h"

namespace scat::train {

struct ModeContext {
  DepthNet depth{nullptr};
  PoseNet pose{nullptr};  // empty when the run has none (TrainsPoseNetwork)
  TrainConfig config;
  std::vector<int> frame_ids;
  torch::Device device = torch::kCPU;
  // Data-parallel training (distributed.h): the ranks' process group, null in one process.
  // A mode averages its gradients (and reports losses) over the ranks before it steps, so
  // every rank takes the step one process would take on the global batch.
  std::shared_ptr<Collective> collective;
  // The global batch and where this rank's slice of it starts (0 in one process).
  int64_t global_batch = 0;
  int64_t batch_offset = 0;
};

// Scalars a step reports. `loss` is the objective θ minimised; times are seconds.
struct StepStats {
  double loss = 0;
  double forward_s = 0, backward_s = 0, optimizer_s = 0;
  std::map<std::string, double> extra;  // mode-specific scalars for the log
};

class TrainingMode {
 public:
  virtual ~TrainingMode() = default;
  virtual std::string name() const = 0;
  // One step on a batch already on the device. INTERNAL if LibTorch throws; a non-finite
  // loss is FAILED_PRECONDITION (the weights are left as they were).
  virtual StatusOr<StepStats> Step(const Batch& batch) = 0;
  virtual void SetLearningRate(double lr) = 0;
  // Optimiser and extra-network state, names without the "train." prefix.
  virtual void CollectState(NamedTensors* out) const = 0;
  virtual Status LoadState(const NamedTensors& in) = 0;
  // Called after the last step of each epoch.
  virtual void OnEpochEnd() {}
  // Called once when a run ends normally: writes the mode's own artefacts into `dir`.
  virtual Status Finish(const std::string& dir) {
    (void)dir;
    return Status::Ok();
  }
};

// Puts the depth network in the state for one training step: training mode, except in
// inference mode while it is frozen (train.freeze_depth_steps: its batch-norm statistics
// stay as they are, like its weights) and, with train.freeze_batchnorm, its batch-norm layers
// always in inference mode.
void PrepareDepthNetwork(DepthNet& depth, const TrainConfig& config, bool frozen);

// Undefined gradients for every parameter of `m`: Adam leaves those parameters and their
// moments alone (train.freeze_depth_steps).
inline void DropGradients(torch::nn::Module& m) {
  for (auto& p : m.parameters()) p.mutable_grad().reset();
}

// The mean of a step's scalar over the ranks; `value` itself in one process.
inline StatusOr<double> MeanOverRanks(const ModeContext& c, double value) {
  if (!c.collective) return value;
  return c.collective->Mean(value);
}

// Averages the defined gradients of `params` over the ranks; nothing in one process.
inline Status AverageGradientsOverRanks(const ModeContext& c, const std::vector<torch::Tensor>& params) {
  return c.collective ? c.collective->AverageGradients(params) : Status::Ok();
}

// In a distributed run with dist.overlap on, a GradientAverager that averages the gradients
// while backward() runs (call FinishAveraging after it); nullptr otherwise, and
// FinishAveraging averages after backward(). A step that freezes the depth network drops its
// gradients after backward(), so it is always averaged after.
inline std::unique_ptr<GradientAverager> StartOverlappedAveraging(const ModeContext& c,
                                                                  const std::vector<torch::Tensor>& params,
                                                                  bool depth_frozen) {
  if (!c.collective || !c.config.dist_overlap || depth_frozen) return nullptr;
  return std::make_unique<GradientAverager>(c.collective.get(), params);
}
inline Status FinishAveraging(const ModeContext& c, const std::vector<torch::Tensor>& params,
                              GradientAverager* overlapped) {
  return overlapped ? overlapped->Finish() : AverageGradientsOverRanks(c, params);
}

// Wall seconds since t (the steps' timings).
inline double SecondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// INVALID_ARGUMENT for an unknown mode.
StatusOr<std::unique_ptr<TrainingMode>> MakeTrainingMode(ModeContext context);

// The adversarial modes (adversarial_mode.cc); INVALID_ARGUMENT unless mode is ada or scat.
StatusOr<std::unique_ptr<TrainingMode>> MakeAdversarialMode(ModeContext context);

// The `supervised` mode (supervised_mode.cc): depth against exact ground truth.
StatusOr<std::unique_ptr<TrainingMode>> MakeSupervisedMode(ModeContext context);

// The loss options a config asks for.
loss::MonodepthLossOptions LossOptionsOf(const TrainConfig& config);

}  // namespace scat::train
