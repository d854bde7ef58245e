// Trainer: the offline training loop of scat-train.
//
//   Create(config)   read the samples, build the networks (random init or
//                    model.init_checkpoint), the training mode and the data loader
//   Resume()         continue from <output.dir>/last.ckpt: weights, optimiser state, LibTorch
//                    RNG state, epoch and position in it, best validation score; the data
//                    order and augmentation are functions of (seed, epoch, index), so the
//                    resumed run takes exactly the steps the uninterrupted one would
//   Run(stop)        epochs of steps; lr = lr0 · gamma^floor(epoch / step_epochs); logs every
//                    output.log_every_steps; last.ckpt every output.checkpoint_every_steps and
//                    at each epoch end; validation at each epoch end (best.ckpt by
//                    output.best_metric); *stop (Ctrl-C) saves last.ckpt and returns
//
// Data-parallel (distributed.h): every rank runs the same steps on its slice of each global
// batch with gradients averaged over the ranks; rank 0 alone writes the run folder, logs and
// validates; a stop (Ctrl-C, SIGTERM, the time limit) on any rank stops all of them at the
// same step; a resumed run continues from the same last.ckpt on every rank.
//
// Run folder (output.dir): last.ckpt (model + "train." state), best.ckpt (model + its
// validation scores), log.jsonl, loss.png, config.yaml, and for ada/scat grad_cos.json and
// grad_cos.png (the gradient-cosine histogram). Every file is written atomically.
//
// Thread-safety: one thread drives a Trainer; `stop` may be set from a signal handler.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "core/checkpoint/checkpoint.h"
#include "core/model/depth_net.h"
#include "core/util/status.h"
#include "trainer/data/loader.h"
#include "trainer/eval/evaluator.h"
#include "trainer/train/config.h"
#include "trainer/train/distributed.h"
#include "trainer/train/mode.h"
#include "trainer/train/progress.h"

namespace scat::train {

struct TrainSummary {
  int64_t steps = 0;          // global steps done in total
  int64_t epochs_done = 0;    // completed epochs
  bool interrupted = false;   // stopped by *stop before the end
  double seconds = 0;         // wall time of this Run
  double images_per_s = 0;    // over this Run
  double data_wait_share = 0;
  std::optional<metrics::DepthErrors> last_validation;
  std::optional<double> best_value;  // of output.best_metric
};

class Trainer {
 public:
  // INVALID_ARGUMENT for a bad config; NOT_FOUND for missing data; errors of LoadModel.
  // With dist.world_size > 1 the trainer first meets the other ranks (Collective::Connect:
  // UNAVAILABLE when they do not come), checks that train.batch_size divides among them and
  // starts every rank from rank 0's weights.
  static StatusOr<std::unique_ptr<Trainer>> Create(const TrainConfig& config, const DistributedOptions& dist = {});
  // The config stored in <dir>/last.ckpt with `overrides` (key=value) applied on top.
  static StatusOr<TrainConfig> ResumeConfig(const std::string& dir, const std::vector<std::string>& overrides);

  // Loads <output.dir>/last.ckpt. NOT_FOUND when absent, errors of ReadCheckpoint (a
  // truncated file is DATA_LOSS and nothing is changed).
  Status Resume();
  StatusOr<TrainSummary> Run(const std::atomic<bool>* stop = nullptr);

  // The training state as a checkpoint (what last.ckpt holds).
  Checkpoint Snapshot() const;

  const TrainConfig& config() const { return config_; }
  int64_t global_step() const { return global_step_; }
  int64_t total_steps() const;
  const SampleList& train_samples() const { return train_->samples(); }
  DepthNet depth() const { return depth_; }

 private:
  Trainer() = default;
  Status SaveLast();
  // What every checkpoint of the run says of itself (architecture, mode, config, data).
  CheckpointMetadata Metadata() const;
  // The networks' weights (detached copies) under `meta`.
  Checkpoint ModelCheckpoint(const CheckpointMetadata& meta) const;
  StatusOr<std::optional<metrics::DepthErrors>> Validate();
  double LearningRateAt(int64_t epoch) const;
  std::string Path(const std::string& name) const;
  // The networks' buffers (batch-norm running statistics and counters).
  std::vector<torch::Tensor> Buffers() const;

  // Whether this process writes the run folder: rank 0, or the only process.
  bool lead() const { return !collective_ || collective_->rank() == 0; }

  TrainConfig config_;
  std::shared_ptr<Collective> collective_;  // data-parallel runs only
  std::vector<int> frame_ids_;
  double depth_scale_ = 1.0;  // metres per depth unit: 1 (relative) unless trained with the stereo frame
  torch::Device device_ = torch::kCPU;
  DepthNet depth_{nullptr};
  PoseNet pose_{nullptr};
  std::unique_ptr<TrainingMode> mode_;
  std::shared_ptr<const MonoDataset> train_;
  std::unique_ptr<DataLoader> loader_;
  // data.aux_root: the auxiliary video and its loader. The batch for global step s is batch
  // s mod n of epoch s div n (n batches per epoch), so a resumed run sees the same ones.
  std::shared_ptr<const MonoDataset> aux_;
  std::unique_ptr<DataLoader> aux_loader_;
  int64_t aux_position_ = -1;  // the global step whose aux batch aux_loader_ hands out next (-1: none started)
  StatusOr<Batch> NextAuxBatch();
  std::string val_root_;
  std::vector<kitti::SplitEntry> val_entries_;
  eval::GtSource val_gt_ = eval::GtSource::kAnnotated;

  // Position: the next step is batch `batch_` of epoch `epoch_`; `global_step_` steps done.
  int64_t epoch_ = 0, batch_ = 0, global_step_ = 0;
  std::optional<double> best_;
  int64_t resumed_from_step_ = -1;
  // Position of the last.ckpt on disk (skips rewriting an identical file).
  int64_t saved_step_ = -1, saved_epoch_ = -1;
  std::chrono::steady_clock::time_point saved_at_ = std::chrono::steady_clock::now();  // last SaveLast (or start)
};

}  // namespace scat::train
