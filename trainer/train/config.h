// TrainConfig: every option of scat-train, with its default and a description.
//
// Options have dotted keys (`train.batch_size`). A YAML file gives them as nested maps
// (`train: {batch_size: 4}`) or dotted keys; `--set key=value` overrides win over the file.
// TrainOptions() lists every key with its type, default and description (what `--help`,
// `--print-config` and the table in docs/training.md show). The effective configuration is stored in each checkpoint's
// metadata (hyperparameters), so a run can be resumed and described from its checkpoint.
//
// Thread-safety: values; the option table is immutable after its first use.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "core/model/precision.h"
#include "core/util/option_table.h"
#include "core/util/status.h"

namespace scat::train {

struct TrainConfig {
  // data.*
  std::string data_root;            // dataset root (KITTI raw layout, or the video folder)
  std::string data_source = "kitti";  // kitti | video
  std::string train_split;          // default: <root>/splits/train_files.txt
  std::string val_split;            // default: <root>/splits/val_files.txt when it exists
  std::string val_gt = "annotated";  // annotated | velodyne
  int val_max_images = 0;            // 0 = all
  int64_t frame_cache_mb = 1024;     // decoded, resized training frames kept in memory; 0 = off
  std::string video_intrinsics;     // video source: intrinsics file (default <root>/intrinsics.txt)
  std::string frame_ids = "0,-1,1";  // integers, and "s" for the stereo frame
  double stereo_baseline = 0.1;       // kDefaultStereoBaseline
  std::string aux_root;             // mode supervised: a video folder adding a self-supervised term
  std::string aux_intrinsics;       // its intrinsics file (default <aux_root>/intrinsics.txt)

  // model.*
  int num_layers = 18;
  double kappa = 1.0;
  std::string kappa_form = "constant";  // constant | per_level
  int width = 640;
  int height = 192;
  double min_depth = 0.1;
  double max_depth = 100.0;
  double pose_translation_gain = 1.0;  // PoseNet translation_gain (1 = Monodepth2)
  std::string init_checkpoint;  // start from these weights (fine-tuning); empty = random init

  // train.*
  std::string mode = "baseline";
  int batch_size = 12;
  int epochs = 20;
  int64_t max_steps = 0;  // stop after this many steps in total; 0 = run all epochs
  double time_limit_minutes = 0;  // end the run (validate, save) after this wall time; 0 = none
  double learning_rate = 1e-4;
  int scheduler_step_epochs = 15;
  double scheduler_gamma = 0.1;
  int64_t seed = 0;
  int threads = 0;  // intra-op threads; 0 = OMP_NUM_THREADS or every core
  std::string device = "cpu";
  int num_workers = 2;
  int prefetch_batches = 4;
  bool channels_last = false;  // NHWC weights and activations (oneDNN's fast layout on CPU)
  std::string precision = "fp32";  // fp32 | bf16 (mixed, networks only) | auto (bf16 where the CPU has it)
  int64_t freeze_depth_steps = 0;  // update only the pose network for this many steps (ada/scat: clean branch only)
  int64_t stereo_warmup_steps = 0;  // with frame 's': depth from the stereo source alone for N steps (self_supervised.h)
  bool freeze_batchnorm = false;  // the depth network's batch-norm layers in inference mode (statistics kept)

  // loss.*
  int num_scales = 4;
  bool automask = true;
  double smoothness_weight = 1e-3;
  double identity_noise = 1e-5;
  double silog_lambda = 0.85;  // mode supervised: variance weight of the scale-invariant log loss
  double pose_weight = 0;      // mode supervised: weight of the exact-pose loss; > 0 trains a pose network
  double aux_weight = 1.0;     // mode supervised with data.aux_root: weight of its self-supervised loss

  // augment.*
  double color_jitter_prob = 0.5;
  double brightness = 0.2;
  double contrast = 0.2;
  double saturation = 0.2;
  double hue = 0.1;
  double flip_prob = 0.5;
  double grayscale_prob = 0;  // the camera look (augment.h): off unless set
  double channel_shuffle_prob = 0;
  double gamma = 0;
  double blur_prob = 0;
  double blur_sigma_max = 1.5;
  double noise_prob = 0;
  double noise_std_max = 0.04;

  // da.* (mode da: offline corruption augmentation of the network inputs)
  std::string da_corruptions = "all";  // "all" or a comma list of KITTI-C names
  std::string da_severities = "1,2,3,4,5";
  double da_probability = 1.0;  // share of samples corrupted

  // scat.* (modes ada and scat; REFERENCE §1)
  double epsilon = 135.0;  // ‖δ‖₂ at 640x192x3; scaled by sqrt(pixels / 122880) at other sizes
  double scat_kappa = 0.7;  // SDN: skip scale used by mode scat when scat.sdn is on
  bool sdn = true;          // mode scat: κ = scat.kappa (off: model.kappa)
  bool buffer = true;       // mode scat: mix in historical generators
  bool projection = true;   // mode scat: PCGrad-project a conflicting adversarial gradient
  bool ramp = true;         // mode scat: warm-up ramp of the adversarial weight
  int64_t ramp_steps = 500;
  double adversarial_weight = 1.0;
  int buffer_size = 10;
  int64_t buffer_push_every_steps = 0;  // 0 = at each epoch end (the paper)
  int buffer_samples = 2;               // j historical generators per step
  double history_fraction = 0.4;        // share of the adversarial batch from historical generators
  std::string generator = "noise";      // noise | image (image-conditioned)
  int generator_channels = 20;
  double generator_lr = 1e-4;
  int64_t random_probe_every_steps = 0;  // 0 = off; else L_adv against white noise of norm ε every N steps
  std::string probe_noise = "white";     // noise families the probe measures (probe_noise.h); white always
  bool probe_depth_error = false;        // the probe also logs each family's abs_rel (needs depth ground truth)

  // output.*
  std::string output_dir = "runs/train";
  int64_t checkpoint_every_steps = 0;  // 0 = at epoch ends only
  double checkpoint_min_interval_s = 60;  // epoch-end saves skipped within this long of the last save
  int log_every_steps = 10;
  std::string best_metric = "abs_rel";  // abs_rel sq_rel rmse rmse_log (lower) | a1 a2 a3 (higher)
  bool plot = true;

  // dist.* (data-parallel training; the ranks come from RANK / WORLD_SIZE, distributed.h)
  int dist_timeout_seconds = 600;  // a rank waits this long for its peers and each collective
  int dist_bucket_mb = 25;         // gradients are averaged in flat buckets of this many MiB
  bool dist_overlap = true;        // average gradients during backward() (baseline, supervised)
  int dist_check_every_steps = 100;  // compare the replicas' weights every this many steps; 0 = never
};

// Every option, in documentation order: scat::OptionTable (core/util/option_table.h) gives
// YAML, --set, --help, --print-config, JSON and the docs' table from it.
const scat::OptionTable<TrainConfig>& TrainOptions();

// Sets one option from text. INVALID_ARGUMENT for an unknown key (naming it) or a value that
// does not parse as the option's type.
Status SetOption(TrainConfig* config, const std::string& key, const std::string& value);
// "key=value" form of SetOption.
Status ApplyOverride(TrainConfig* config, const std::string& assignment);
// Reads a YAML file into `config` (keys it does not mention keep their values).
// NOT_FOUND / INVALID_ARGUMENT naming the file and key.
Status LoadConfigFile(TrainConfig* config, const std::string& path);
Status LoadConfigYaml(TrainConfig* config, const std::string& yaml_text);

// Checks combinations (sizes multiples of 32, positive counts, known enum values).
Status ValidateConfig(const TrainConfig& config);

// The arithmetic train.precision asks for on train.device: bf16 on a CUDA device as asked
// (CUDA has its own bfloat16); otherwise ParsePrecision's answer for this CPU, its errors
// prefixed with the key.
StatusOr<Precision> TrainingPrecision(const TrainConfig& config);

// Flat {key: value} JSON of every option, and back (unknown keys rejected).
nlohmann::json ConfigToJson(const TrainConfig& config);
StatusOr<TrainConfig> ConfigFromJson(const nlohmann::json& j);
// A YAML document of every option, with its description as a comment.
std::string ConfigToYaml(const TrainConfig& config);

// The κ the depth network is built with: scat.kappa for mode scat with scat.sdn on,
// model.kappa otherwise.
double EffectiveKappa(const TrainConfig& config);

// What an adversarially trained checkpoint says about its training (hyperparameters
// "adversarial"): {"epsilon_640x192", "epsilon", "kappa", "components": {sdn, buffer,
// projection, ramp}, "buffer": {size, push_every_steps, samples, history_fraction},
// "ramp_steps", "adversarial_weight", "generator"}.
nlohmann::json AdversarialSummary(const TrainConfig& config);

// The parsed frame ids ("0,-1,1" → {0, −1, 1}; "s" → kStereoFrameId, at most once).
StatusOr<std::vector<int>> ParseFrameIds(const std::string& text);

// A warning when the step schedule would take the learning rate below 1/1000 of its start
// early in the run (a small training set makes epochs, and so the schedule, short: 8 samples
// in batches of 4 decay it 10x every 30 steps); empty otherwise.
std::string ScheduleWarning(const TrainConfig& config, int64_t batches_per_epoch, int64_t total_steps);

// Whether the run has a pose network: a self-supervised mode with a temporal source in
// `frame_ids`, or mode supervised with loss.pose_weight > 0 or data.aux_root and a temporal
// source. Plain
// mode supervised and stereo-only runs ("0,s") build none, and their checkpoints hold none
// (metadata has_pose false).
bool TrainsPoseNetwork(const TrainConfig& config, const std::vector<int>& frame_ids);

}  // namespace scat::train
