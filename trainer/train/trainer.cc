#include "trainer/train/trainer.h"

#include <ATen/CPUGeneratorImpl.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/checkpoint/model_checkpoint.h"
#include "core/checkpoint/module_state.h"
#include "core/estimator/depth_estimator.h"
#include "core/estimator/depth_model.h"
#include "core/io/file.h"
#include "core/kitti/split.h"
#include "core/metrics/robustness_sweep.h"
#include "core/util/threads.h"
#include "trainer/train/self_supervised.h"

namespace scat::train {
namespace fs = std::filesystem;

namespace {

// A video folder's intrinsics file: `given`, or <folder>/intrinsics.txt when empty.
std::string IntrinsicsFile(const std::string& folder, const std::string& given) {
  return given.empty() ? folder + "/intrinsics.txt" : given;
}

constexpr const char* kTrainPrefix = "train.";

bool FileExists(const std::string& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool LowerIsBetter(const std::string& metric) { return metric != "a1" && metric != "a2" && metric != "a3"; }

double Metric(const metrics::DepthErrors& e, const std::string& name) {
  const auto j = eval::ErrorsToJson(e);
  return j.at(name).get<double>();
}

Architecture ArchitectureOf(const TrainConfig& c) {
  Architecture a;
  a.num_layers = c.num_layers;
  a.kappa = EffectiveKappa(c);
  a.kappa_form = c.kappa_form == "per_level" ? KappaForm::kPerLevel : KappaForm::kConstant;
  a.width = c.width;
  a.height = c.height;
  a.min_depth = c.min_depth;
  a.max_depth = c.max_depth;
  return a;
}

torch::Tensor RngState() {
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  return gen.get_state();
}

void SetRngState(const torch::Tensor& state) {
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(state);
}

// da.* → the dataset's input corruption. INVALID_ARGUMENT naming a bad corruption or severity.
StatusOr<InputCorruption> InputCorruptionOf(const TrainConfig& c) {
  InputCorruption ic;
  ic.probability = c.da_probability;
  auto names = metrics::ParseCorruptionList(c.da_corruptions);
  if (!names.ok()) return names.status().WithContext("da.corruptions");
  auto severities = metrics::ParseSeverityList(c.da_severities);
  if (!severities.ok()) return severities.status().WithContext("da.severities");
  ic.names = std::move(*names);
  ic.severities = std::move(*severities);
  return ic;
}

NamedTensors Detached(const NamedTensors& in) {
  NamedTensors out;
  out.reserve(in.size());
  for (const auto& [n, t] : in) out.emplace_back(n, t.detach().cpu().clone());
  return out;
}

}  // namespace

std::vector<torch::Tensor> Trainer::Buffers() const {
  std::vector<torch::Tensor> out = depth_->buffers();
  if (pose_) {
    for (const auto& b : pose_->buffers()) out.push_back(b);
  }
  return out;
}

std::string Trainer::Path(const std::string& name) const { return (fs::path(config_.output_dir) / name).string(); }

double Trainer::LearningRateAt(int64_t epoch) const {
  return config_.learning_rate * std::pow(config_.scheduler_gamma, static_cast<double>(epoch / config_.scheduler_step_epochs));
}

int64_t Trainer::total_steps() const {
  int64_t t = loader_->batches_per_epoch() * config_.epochs;
  if (config_.max_steps > 0) t = std::min(t, config_.max_steps);
  return t;
}

StatusOr<std::unique_ptr<Trainer>> Trainer::Create(const TrainConfig& config, const DistributedOptions& dist) {
  RETURN_IF_ERROR(ValidateConfig(config));
  if (config.data_root.empty()) return InvalidArgumentError("data.root is not set (--data DIR or --set data.root=DIR)");
  if (dist.world_size > 1 && config.batch_size % dist.world_size != 0) {
    return InvalidArgumentError("train.batch_size " + std::to_string(config.batch_size) + " (the global batch) does not divide among " +
                                std::to_string(dist.world_size) + " ranks");
  }
  std::unique_ptr<Trainer> t(new Trainer());
  t->config_ = config;
  if (dist.world_size > 1) {
    DistributedOptions o = dist;
    o.timeout = std::chrono::seconds(config.dist_timeout_seconds);
    o.bucket_bytes = int64_t{config.dist_bucket_mb} << 20;
    spdlog::info("rank {} of {}: meeting the others at {}:{}", o.rank, o.world_size, o.master_addr, o.master_port);
    ASSIGN_OR_RETURN(t->collective_, Collective::Connect(o));
  }
  ASSIGN_OR_RETURN(t->frame_ids_, ParseFrameIds(config.frame_ids));
  ASSIGN_OR_RETURN(t->device_, ParseDevice(config.device));
  const int threads = ConfigureTorchThreads(config.threads);
  spdlog::info("LibTorch intra-op threads: {}", threads);
  torch::manual_seed(static_cast<uint64_t>(config.seed));

  // Samples.
  SampleList samples;
  if (config.data_source == "kitti") {
    const std::string split = config.train_split.empty() ? config.data_root + "/splits/train_files.txt" : config.train_split;
    ASSIGN_OR_RETURN(auto entries, kitti::ReadSplitFile(split));
    ASSIGN_OR_RETURN(samples, KittiSamples(config.data_root, entries, t->frame_ids_, config.stereo_baseline));
    spdlog::info("training split {}: {} samples ({} skipped: a neighbour frame is missing)", split,
                 samples.samples.size(), samples.skipped_missing_neighbours);
  } else {
    ASSIGN_OR_RETURN(samples, VideoFolderSamples(config.data_root, IntrinsicsFile(config.data_root, config.video_intrinsics),
                                                 t->frame_ids_));
    spdlog::info("video folder {}: {} samples ({} frames at the ends skipped)", config.data_root, samples.samples.size(),
                 samples.skipped_missing_neighbours);
  }
  if (!samples.samples.empty() && samples.samples.front().stereo_baseline_m > 0 && config.mode != "supervised") {
    // Stereo-trained depth is in baseline units: depth_scale turns it into metres.
    double metres = 0;
    for (const auto& s : samples.samples) metres += s.stereo_baseline_m;
    metres /= static_cast<double>(samples.samples.size());
    t->depth_scale_ = metres / config.stereo_baseline;
    spdlog::info("stereo frame: baseline {:.4f} m = {} depth units, so the checkpoints' depth_scale is {:.3f} m per unit",
                 metres, config.stereo_baseline, t->depth_scale_);
    if (HasTemporalSource(t->frame_ids_) && config.stereo_warmup_steps == 0 && config.init_checkpoint.empty()) {
      spdlog::warn("mono + stereo from scratch without train.stereo_warmup_steps: the depth tends to settle on the pose "
                   "network's scale, not the baseline's, and depth_scale would then be wrong (docs/training.md)");
    }
  }
  if (static_cast<int>(samples.samples.size()) < config.batch_size) {
    return InvalidArgumentError("only " + std::to_string(samples.samples.size()) + " training samples, fewer than one batch of " +
                                std::to_string(config.batch_size));
  }

  // Validation.
  if (config.val_split != "none") {
    std::string split = config.val_split;
    if (split.empty() && config.data_source == "kitti" && FileExists(config.data_root + "/splits/val_files.txt")) {
      split = config.data_root + "/splits/val_files.txt";
    }
    if (!split.empty()) {
      ASSIGN_OR_RETURN(t->val_entries_, kitti::ReadSplitFile(split));
      t->val_root_ = config.data_root;
      t->val_gt_ = config.val_gt == "velodyne" ? eval::GtSource::kVelodyne : eval::GtSource::kAnnotated;
      spdlog::info("validation split {}: {} images", split, t->val_entries_.size());
    }
  }

  // Networks.
  const Architecture arch = ArchitectureOf(config);
  RETURN_IF_ERROR(arch.Validate());
  t->depth_ = DepthNet(arch);
  if (TrainsPoseNetwork(config, t->frame_ids_)) t->pose_ = PoseNet(config.num_layers, config.pose_translation_gain);
  if (!config.init_checkpoint.empty()) {
    ASSIGN_OR_RETURN(auto bundle, LoadModel(config.init_checkpoint, torch::kCPU));
    RETURN_IF_ERROR(LoadState(*t->depth_, CollectState(*bundle.depth, "depth."), "depth."));
    const bool pose_loaded = bundle.pose && t->pose_;
    if (pose_loaded) {
      // The gain is not in the weights: a pose network trained with another one predicts
      // translations that many times too large or small.
      double gain = 1.0;
      const auto& hp = bundle.metadata.hyperparameters;
      if (hp.contains("config") && hp["config"].contains("model.pose_translation_gain")) {
        gain = hp["config"]["model.pose_translation_gain"].get<double>();
      }
      if (gain != config.pose_translation_gain) {
        return InvalidArgumentError(fmt::format(
            "model.pose_translation_gain is {:g}, but {}'s pose network was trained with {:g}: set the same gain",
            config.pose_translation_gain, config.init_checkpoint, gain));
      }
    }
    if (pose_loaded) RETURN_IF_ERROR(LoadState(*t->pose_, CollectState(*bundle.pose, "pose."), "pose."));
    spdlog::info("initialised from {} ({}{})", config.init_checkpoint, bundle.metadata.training_mode,
                 !t->pose_ ? "" : pose_loaded ? ", with its pose network" : ", pose network fresh");
  }
  t->depth_->to(t->device_);
  if (t->pose_) t->pose_->to(t->device_);
  if (t->collective_) {  // every rank starts from rank 0's weights and batch-norm statistics
    std::vector<torch::Tensor> state = NetworkParameters(t->depth_, t->pose_);
    for (const auto& b : t->Buffers()) state.push_back(b);
    RETURN_IF_ERROR(t->collective_->Broadcast(state));
  }

  ModeContext ctx;
  ctx.depth = t->depth_;
  ctx.pose = t->pose_;
  ctx.config = config;
  ctx.frame_ids = t->frame_ids_;
  ctx.device = t->device_;
  ctx.collective = t->collective_;
  ctx.global_batch = config.batch_size;
  ctx.batch_offset = t->collective_ ? t->collective_->rank() * (config.batch_size / t->collective_->world_size()) : 0;
  ASSIGN_OR_RETURN(t->mode_, MakeTrainingMode(std::move(ctx)));

  DatasetOptions dopt;
  dopt.width = config.width;
  dopt.height = config.height;
  dopt.num_scales = config.num_scales;
  dopt.augment = true;
  dopt.seed = static_cast<uint64_t>(config.seed);
  dopt.augment_options.color_jitter_prob = config.color_jitter_prob;
  dopt.augment_options.brightness = config.brightness;
  dopt.augment_options.contrast = config.contrast;
  dopt.augment_options.saturation = config.saturation;
  dopt.augment_options.hue = config.hue;
  dopt.augment_options.flip_prob = config.flip_prob;
  dopt.augment_options.grayscale_prob = config.grayscale_prob;
  dopt.augment_options.channel_shuffle_prob = config.channel_shuffle_prob;
  dopt.augment_options.gamma = config.gamma;
  dopt.augment_options.blur_prob = config.blur_prob;
  dopt.augment_options.blur_sigma_max = config.blur_sigma_max;
  dopt.augment_options.noise_prob = config.noise_prob;
  dopt.augment_options.noise_std_max = config.noise_std_max;
  dopt.load_depth_gt = config.mode == "supervised" || config.probe_depth_error;
  dopt.load_poses = config.mode == "supervised" && config.pose_weight > 0;  // not for data.aux_root alone
  dopt.frame_cache_bytes = static_cast<size_t>(config.frame_cache_mb) << 20;
  if (config.mode == "da") {
    ASSIGN_OR_RETURN(dopt.corruption, InputCorruptionOf(config));
    spdlog::info("da mode: {} corruption(s), severities {}, probability {}", dopt.corruption.names.size(), config.da_severities,
                 config.da_probability);
  }
  t->train_ = std::make_shared<MonoDataset>(std::move(samples), dopt);
  if (!config.aux_root.empty()) {
    ASSIGN_OR_RETURN(auto aux_samples, VideoFolderSamples(config.aux_root, IntrinsicsFile(config.aux_root, config.aux_intrinsics),
                                                          t->frame_ids_));
    if (static_cast<int>(aux_samples.samples.size()) < config.batch_size) {
      return InvalidArgumentError("data.aux_root " + config.aux_root + " has " + std::to_string(aux_samples.samples.size()) +
                                  " samples, fewer than one batch of " + std::to_string(config.batch_size));
    }
    spdlog::info("auxiliary video {}: {} samples, self-supervised term weight {}", config.aux_root,
                 aux_samples.samples.size(), config.aux_weight);
    DatasetOptions aopt = dopt;
    aopt.load_depth_gt = false;
    aopt.load_poses = false;
    aopt.seed = dopt.seed + 1;
    t->aux_ = std::make_shared<MonoDataset>(std::move(aux_samples), aopt);
  }
  LoaderOptions lopt;
  lopt.batch_size = config.batch_size;
  lopt.num_workers = config.num_workers;
  lopt.prefetch_batches = config.prefetch_batches;
  lopt.seed = static_cast<uint64_t>(config.seed);
  if (t->collective_) {
    lopt.rank = t->collective_->rank();
    lopt.world_size = t->collective_->world_size();
  }
  if (t->aux_) {
    LoaderOptions alopt = lopt;
    alopt.seed = lopt.seed + 1;
    t->aux_loader_ = std::make_unique<DataLoader>(t->aux_, alopt);
  }
  t->loader_ = std::make_unique<DataLoader>(t->train_, lopt);
  const std::string schedule = ScheduleWarning(config, t->loader_->batches_per_epoch(), t->total_steps());
  if (!schedule.empty()) spdlog::warn("{}", schedule);
  return t;
}

StatusOr<Batch> Trainer::NextAuxBatch() {
  const int64_t n = aux_loader_->batches_per_epoch();
  // A new epoch, or a position the loader is not at (the first step, a resume): start there.
  if (global_step_ % n == 0 || aux_position_ != global_step_) {
    aux_loader_->StartEpoch(global_step_ / n, global_step_ % n);
  }
  auto next = aux_loader_->Next();
  if (!next) return InternalError("the auxiliary loader gave no batch at step " + std::to_string(global_step_));
  if (!next->ok()) return next->status();
  aux_position_ = global_step_ + 1;
  return std::move(next->value());
}

CheckpointMetadata Trainer::Metadata() const {
  CheckpointMetadata meta;
  meta.architecture = depth_->arch();
  meta.training_mode = config_.mode;
  meta.depth_scale = depth_scale_;
  meta.hyperparameters = {{"config", ConfigToJson(config_)}};
  if (config_.mode == "ada" || config_.mode == "scat") meta.hyperparameters["adversarial"] = AdversarialSummary(config_);
  meta.data = {{"root", config_.data_root},
               {"source", config_.data_source},
               {"train_split", config_.train_split},
               {"train_samples", train_->size()},
               {"skipped_missing_neighbours", train_->samples().skipped_missing_neighbours}};
  return meta;
}

Checkpoint Trainer::ModelCheckpoint(const CheckpointMetadata& meta) const {
  Checkpoint c = CheckpointFromModel(meta, depth_, pose_);
  c.tensors = Detached(c.tensors);
  return c;
}

Checkpoint Trainer::Snapshot() const {
  CheckpointMetadata meta = Metadata();
  meta.hyperparameters["resume"] = {{"epoch", epoch_},
                                    {"batch", batch_},
                                    {"global_step", global_step_},
                                    {"best", best_ ? nlohmann::json(*best_) : nlohmann::json(nullptr)}};
  Checkpoint c = ModelCheckpoint(meta);
  NamedTensors state;
  mode_->CollectState(&state);
  for (auto& [n, t] : Detached(state)) c.tensors.emplace_back(kTrainPrefix + n, t);
  c.tensors.emplace_back(std::string(kTrainPrefix) + "rng_state", RngState().clone());
  return c;
}

Status Trainer::SaveLast() {
  if (saved_step_ == global_step_ && saved_epoch_ == epoch_) return Status::Ok();  // already on disk
  if (lead()) RETURN_IF_ERROR(WriteCheckpoint(Path("last.ckpt"), Snapshot()));
  saved_step_ = global_step_;
  saved_epoch_ = epoch_;
  saved_at_ = std::chrono::steady_clock::now();
  return Status::Ok();
}

StatusOr<TrainConfig> Trainer::ResumeConfig(const std::string& dir, const std::vector<std::string>& overrides) {
  ASSIGN_OR_RETURN(auto meta, ReadCheckpointMetadata((fs::path(dir) / "last.ckpt").string()));
  if (!meta.hyperparameters.contains("config")) {
    return FailedPreconditionError(dir + "/last.ckpt was not written by scat-train (no configuration)");
  }
  ASSIGN_OR_RETURN(auto config, ConfigFromJson(meta.hyperparameters["config"]));
  for (const auto& o : overrides) RETURN_IF_ERROR(ApplyOverride(&config, o));
  config.output_dir = dir;
  return config;
}

Status Trainer::Resume() {
  ASSIGN_OR_RETURN(auto ckpt, ReadCheckpoint(Path("last.ckpt")));
  const auto& resume = ckpt.metadata.hyperparameters.value("resume", nlohmann::json::object());
  if (!resume.contains("global_step")) return FailedPreconditionError(Path("last.ckpt") + " holds no training position");
  NamedTensors train_state;
  torch::Tensor rng;
  for (const auto& [n, t] : ckpt.tensors) {
    if (n.rfind(kTrainPrefix, 0) != 0) continue;
    std::string name = n.substr(std::string(kTrainPrefix).size());
    if (name == "rng_state") {
      rng = t;
    } else {
      train_state.emplace_back(name, t);
    }
  }
  // Each LoadState checks all its tensors before copying any; a failure here ends the run.
  RETURN_IF_ERROR(LoadState(*depth_, ckpt.tensors, "depth."));
  if (pose_) RETURN_IF_ERROR(LoadState(*pose_, ckpt.tensors, "pose."));
  RETURN_IF_ERROR(mode_->LoadState(train_state));
  if (rng.defined()) SetRngState(rng);
  epoch_ = resume.value("epoch", int64_t{0});
  batch_ = resume.value("batch", int64_t{0});
  global_step_ = resume.value("global_step", int64_t{0});
  if (resume.contains("best") && resume["best"].is_number()) best_ = resume["best"].get<double>();
  resumed_from_step_ = global_step_;
  spdlog::info("resumed {} at step {} (epoch {}, batch {})", Path("last.ckpt"), global_step_, epoch_, batch_);
  return Status::Ok();
}

StatusOr<std::optional<metrics::DepthErrors>> Trainer::Validate() {
  if (val_entries_.empty()) return std::optional<metrics::DepthErrors>();
  ASSIGN_OR_RETURN(auto bundle, ModelFromCheckpoint(CheckpointFromModel(Metadata(), depth_, pose_), device_));
  std::shared_ptr<const DepthModel> model = MakeTorchDepthModel(std::move(bundle), device_);
  DepthEstimatorOptions eopt;
  eopt.device = config_.device;
  ASSIGN_OR_RETURN(auto estimator, DepthEstimator::Create(model, eopt));
  eval::EvaluationOptions opt;
  opt.gt = val_gt_;
  opt.max_images = config_.val_max_images;
  opt.threads = config_.num_workers;
  ASSIGN_OR_RETURN(auto result, eval::EvaluateDepth(*estimator, val_root_, val_entries_, opt));
  return std::optional<metrics::DepthErrors>(result.mean);
}

StatusOr<TrainSummary> Trainer::Run(const std::atomic<bool>* stop) {
  // Rank 0 (or the only process) prepares the run folder; the ranks then agree to start.
  std::optional<JsonlLog> log;
  Status start = Status::Ok();
  if (lead()) {
    start = [&]() -> Status {
      std::error_code ec;
      fs::create_directories(config_.output_dir, ec);
      if (ec) return InternalError("cannot create " + config_.output_dir + ": " + ec.message());
      if (resumed_from_step_ < 0 && FileExists(Path("last.ckpt"))) {
        return FailedPreconditionError(config_.output_dir +
                                       " already holds a run (last.ckpt): resume it with --resume or choose another output.dir");
      }
      // Temporary files of a writer that was killed mid-write: this run owns the folder now,
      // and each can be as large as a checkpoint.
      for (const auto& e : fs::directory_iterator(config_.output_dir, ec)) {
        const std::string name = e.path().filename().string();
        if (e.is_regular_file() && IsAtomicWriteTemporary(name)) {
          std::error_code rm;
          fs::remove(e.path(), rm);
          if (rm) {
            spdlog::warn("cannot remove {} (left by an interrupted write): {}", e.path().string(), rm.message());
          } else {
            spdlog::warn("removed {} (left by an interrupted write)", e.path().string());
          }
        }
      }
      RETURN_IF_ERROR(WriteFileAtomic(Path("config.yaml"), ConfigToYaml(config_)));
      ASSIGN_OR_RETURN(auto opened, JsonlLog::Open(Path("log.jsonl"), std::max<int64_t>(resumed_from_step_, 0)));
      log.emplace(std::move(opened));
      return Status::Ok();
    }();
  }
  if (collective_) {
    ASSIGN_OR_RETURN(const bool failed, collective_->Any(!start.ok()));
    if (failed && start.ok()) return Status(StatusCode::kAborted, "rank 0 could not start the run (see its log)");
  }
  RETURN_IF_ERROR(start);
  auto append = [&](const nlohmann::json& rec) { return log ? log->Append(rec) : Status::Ok(); };

  const bool tty = ::isatty(2) == 1;
  const int64_t total = total_steps();
  const int64_t per_epoch = loader_->batches_per_epoch();
  const auto run_start = std::chrono::steady_clock::now();
  const int64_t first_step = global_step_;
  auto window_start = run_start;
  double window_wait = 0, window_fwd = 0, window_bwd = 0, window_opt = 0, window_loss = 0, total_wait = 0;
  int window_steps = 0;
  TrainSummary summary;
  int64_t validated_at = -1;

  auto validate = [&]() -> Status {
    if (!lead()) return Status::Ok();  // rank 0 validates; the others wait at the next step
    ASSIGN_OR_RETURN(auto errors, Validate());
    validated_at = global_step_;
    if (!errors) return Status::Ok();
    summary.last_validation = errors;
    nlohmann::json rec = {{"step", global_step_}, {"epoch", epoch_}};
    const nlohmann::json values = eval::ErrorsToJson(*errors);
    for (const auto& [k, v] : values.items()) rec["val_" + k] = v;
    RETURN_IF_ERROR(append(rec));
    const double value = Metric(*errors, config_.best_metric);
    spdlog::info("validation at step {}: abs_rel {:.4f} sq_rel {:.4f} rmse {:.3f} a1 {:.4f}", global_step_, errors->abs_rel,
                 errors->sq_rel, errors->rmse, errors->a1);
    const bool better = !best_ || (LowerIsBetter(config_.best_metric) ? value < *best_ : value > *best_);
    if (better) {
      best_ = value;
      CheckpointMetadata meta = Metadata();
      meta.evaluation["validation"] = {{"step", global_step_}, {"gt", eval::GtSourceName(val_gt_)}, {"images", val_entries_.size()},
                                         {"errors", eval::ErrorsToJson(*errors)}};
      RETURN_IF_ERROR(WriteCheckpoint(Path("best.ckpt"), ModelCheckpoint(meta)));
      spdlog::info("best {} so far ({:.4f}): wrote {}", config_.best_metric, value, Path("best.ckpt"));
    }
    summary.best_value = best_;
    return Status::Ok();
  };

  bool done = global_step_ >= total;
  while (!done && epoch_ < config_.epochs) {
    const double lr = LearningRateAt(epoch_);
    mode_->SetLearningRate(lr);
    loader_->StartEpoch(epoch_, batch_);
    for (;;) {
      double wait = 0;
      auto next = loader_->Next(&wait);
      if (!next) break;
      if (!next->ok()) return next->status();
      Batch batch = device_.is_cpu() ? std::move(next->value()) : next->value().To(device_);
      if (aux_loader_) {
        ASSIGN_OR_RETURN(Batch aux, NextAuxBatch());
        batch.aux = std::make_shared<Batch>(device_.is_cpu() ? std::move(aux) : aux.To(device_));
      }
      ASSIGN_OR_RETURN(auto stats, mode_->Step(batch));
      // Batch norm's running statistics follow rank 0's, as PyTorch DDP's broadcast_buffers.
      if (collective_) RETURN_IF_ERROR(collective_->Broadcast(Buffers()));
      ++batch_;
      ++global_step_;
      window_wait += wait;
      total_wait += wait;
      window_fwd += stats.forward_s;
      window_bwd += stats.backward_s;
      window_opt += stats.optimizer_s;
      window_loss += stats.loss;
      ++window_steps;
      const bool last_step = global_step_ >= total;
      if (global_step_ % config_.log_every_steps == 0 || last_step) {
        const auto now = std::chrono::steady_clock::now();
        const double window_s = std::chrono::duration<double>(now - window_start).count();
        const double run_s = std::chrono::duration<double>(now - run_start).count();
        StepRecord r;
        r.step = global_step_;
        r.epoch = epoch_;
        r.loss = window_loss / window_steps;
        r.lr = lr;
        r.images_per_s = window_s > 0 ? window_steps * config_.batch_size / window_s : 0;
        r.data_wait_share = window_s > 0 ? window_wait / window_s : 0;
        r.forward_s = window_fwd / window_steps;
        r.backward_s = window_bwd / window_steps;
        r.optimizer_s = window_opt / window_steps;
        r.data_s = window_wait / window_steps;
        for (const auto& [k, v] : stats.extra) r.extra[k] = v;
        const double eta = run_s / static_cast<double>(global_step_ - first_step) * static_cast<double>(total - global_step_);
        const std::string line = ProgressLine(r, total, eta);
        if (lead()) {  // rank 0 reports for the run
          if (tty) {
            std::fprintf(stderr, "\r%s", line.c_str());
            if (last_step) std::fprintf(stderr, "\n");
          } else {
            std::fprintf(stderr, "%s\n", line.c_str());
          }
          std::fflush(stderr);
        }
        RETURN_IF_ERROR(append(r.ToJson()));
        window_start = now;
        window_wait = window_fwd = window_bwd = window_opt = window_loss = 0;
        window_steps = 0;
      }
      bool interrupted = stop != nullptr && stop->load();
      bool time_up = config_.time_limit_minutes > 0 &&
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count() >
                         60.0 * config_.time_limit_minutes;
      if (collective_) {  // the ranks stop together, at the same step (one all-reduce)
        ASSIGN_OR_RETURN(const std::vector<bool> any, collective_->Any({interrupted, time_up}));
        interrupted = any[0];
        time_up = any[1];
        if (config_.dist_check_every_steps > 0 && global_step_ % config_.dist_check_every_steps == 0) {
          ASSIGN_OR_RETURN(const bool same, collective_->Identical(NetworkParameters(depth_, pose_)));
          if (!same) return InternalError("the ranks' weights differ at step " + std::to_string(global_step_));
        }
      }
      if ((config_.checkpoint_every_steps > 0 && global_step_ % config_.checkpoint_every_steps == 0) || interrupted) {
        RETURN_IF_ERROR(SaveLast());
      }
      if (interrupted) {
        if (tty) std::fprintf(stderr, "\n");
        spdlog::info("interrupted at step {}: saved {}", global_step_, Path("last.ckpt"));
        summary.interrupted = true;
        done = true;
        break;
      }
      if (last_step || time_up) {
        if (!last_step) spdlog::info("time limit of {} min reached at step {}", config_.time_limit_minutes, global_step_);
        done = true;
        break;
      }
    }
    if (summary.interrupted) break;
    if (batch_ >= per_epoch) {  // the epoch is complete
      ++epoch_;
      batch_ = 0;
      mode_->OnEpochEnd();
      RETURN_IF_ERROR(validate());
      // On a small data set an epoch is a few steps, and a full training state is hundreds of
      // MB: at most one epoch-end save per output.checkpoint_min_interval_s.
      const double since_save = std::chrono::duration<double>(std::chrono::steady_clock::now() - saved_at_).count();
      if (since_save >= config_.checkpoint_min_interval_s) RETURN_IF_ERROR(SaveLast());
      ++summary.epochs_done;
    }
  }
  if (!summary.interrupted) {
    if (validated_at != global_step_) RETURN_IF_ERROR(validate());
    RETURN_IF_ERROR(SaveLast());
    if (lead()) RETURN_IF_ERROR(mode_->Finish(config_.output_dir));
    if (config_.plot && lead()) {
      ASSIGN_OR_RETURN(auto records, ReadJsonl(Path("log.jsonl")));
      Status s = WriteLossPlot(Path("loss.png"), records, config_.mode + " training loss");
      if (!s.ok()) spdlog::warn("no loss plot: {}", s.ToString());
    }
  }
  summary.steps = global_step_;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
  const int64_t steps_here = global_step_ - first_step;
  summary.images_per_s = summary.seconds > 0 ? steps_here * config_.batch_size / summary.seconds : 0;
  summary.data_wait_share = summary.seconds > 0 ? total_wait / summary.seconds : 0;
  return summary;
}

}  // namespace scat::train
