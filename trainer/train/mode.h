// TrainingMode: what one optimisation step does. The trainer owns the loop (data, schedule,
// checkpoints, validation); a mode owns its optimisers and any extra networks (the SCAT
// modes add an adversarial generator and its own optimiser), and says what of them goes into
// a checkpoint.
//
// Modes: "baseline" (Monodepth2: depth + pose, one Adam over both).
//
// Thread-safety: one training thread.
#pragma once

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

namespace scat::train {

struct ModeContext {
  DepthNet depth{nullptr};
  PoseNet pose{nullptr};
  TrainConfig config;
  std::vector<int> frame_ids;
  torch::Device device = torch::kCPU;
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
};

// INVALID_ARGUMENT for an unknown mode.
StatusOr<std::unique_ptr<TrainingMode>> MakeTrainingMode(ModeContext context);

// The loss options a config asks for.
loss::MonodepthLossOptions LossOptionsOf(const TrainConfig& config);

}  // namespace scat::train
