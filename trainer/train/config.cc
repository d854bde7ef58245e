#include "trainer/train/config.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <set>
#include <sstream>
#include <variant>

#include "core/io/file.h"
#include "core/model/precision.h"
#include "core/util/utf8.h"
#include "trainer/adversarial/perturbation.h"
#include "trainer/adversarial/probe_noise.h"
#include "trainer/data/samples.h"

namespace scat::train {
namespace {

using Table = scat::OptionTable<TrainConfig>;

template <typename T>
Table::Option Bind(std::string key, T TrainConfig::*member, std::string description) {
  return Table::Field(std::move(key), member, std::move(description));
}

std::vector<Table::Option> Options() {
  return {
      Bind("data.root", &TrainConfig::data_root, "dataset root: KITTI raw layout (KITTI, TinyCity) or a folder of video frames"),
      Bind("data.source", &TrainConfig::data_source, "kitti (split files) | video (a folder of frames + intrinsics file)"),
      Bind("data.train_split", &TrainConfig::train_split, "training split file; empty = <root>/splits/train_files.txt"),
      Bind("data.val_split", &TrainConfig::val_split, "validation split; empty = <root>/splits/val_files.txt when present, 'none' = no validation"),
      Bind("data.val_gt", &TrainConfig::val_gt, "validation ground truth: annotated (uint16 PNG) | velodyne"),
      Bind("data.val_max_images", &TrainConfig::val_max_images, "validate on at most this many images; 0 = all"),
      Bind("data.frame_cache_mb", &TrainConfig::frame_cache_mb, "memory for decoded, resized training frames, MiB (0 = decode every time)"),
      Bind("data.video_intrinsics", &TrainConfig::video_intrinsics, "video source: file with 'fx fy cx cy width height'; empty = <root>/intrinsics.txt"),
      Bind("data.frame_ids", &TrainConfig::frame_ids,
           "target and source frame offsets, target first; 's' adds the other camera's frame (stereo, KITTI layout)"),
      Bind("data.stereo_baseline", &TrainConfig::stereo_baseline,
           "frame 's': camera baseline in depth units (Monodepth2's 0.1 for KITTI's 0.54 m: a unit is 5.4 m)"),
      Bind("data.aux_root", &TrainConfig::aux_root, "mode supervised: a video folder (one drive, or one per subfolder) whose frames add a self-supervised term to every step (real video beside synthetic depth); empty = off"),
      Bind("data.aux_intrinsics", &TrainConfig::aux_intrinsics, "intrinsics file of data.aux_root (default <aux_root>/intrinsics.txt; subfolders use their own)"),
      Bind("model.num_layers", &TrainConfig::num_layers, "ResNet depth of both encoders: 18 | 34 | 50"),
      Bind("model.kappa", &TrainConfig::kappa, "skip-connection scale kappa of the depth decoder (1 = standard UNet)"),
      Bind("model.kappa_form", &TrainConfig::kappa_form, "constant (kappa on every skip) | per_level (kappa^(level-1))"),
      Bind("model.width", &TrainConfig::width, "training width in pixels (multiple of 32)"),
      Bind("model.height", &TrainConfig::height, "training height in pixels (multiple of 32)"),
      Bind("model.min_depth", &TrainConfig::min_depth, "disp_to_depth minimum depth"),
      Bind("model.max_depth", &TrainConfig::max_depth, "disp_to_depth maximum depth"),
      Bind("model.pose_translation_gain", &TrainConfig::pose_translation_gain, "multiplies the pose network's translation (1 = Monodepth2's x0.01 output); 100 makes metric pre-training on exact poses feasible; must match the init checkpoint's"),
      Bind("model.init_checkpoint", &TrainConfig::init_checkpoint, "start from the weights of this .ckpt (fine-tuning); empty = random init"),
      Bind("train.mode", &TrainConfig::mode, "training mode: baseline | da (corrupted inputs) | ada (vanilla adversarial) | scat | supervised (exact depth)"),
      Bind("train.batch_size", &TrainConfig::batch_size, "samples per step"),
      Bind("train.epochs", &TrainConfig::epochs, "passes over the training split"),
      Bind("train.max_steps", &TrainConfig::max_steps, "stop after this many steps in total; 0 = all epochs"),
      Bind("train.time_limit_minutes", &TrainConfig::time_limit_minutes, "end the run normally (validate, save) after this many minutes of this process; 0 = no limit"),
      Bind("train.learning_rate", &TrainConfig::learning_rate, "Adam learning rate"),
      Bind("train.scheduler_step_epochs", &TrainConfig::scheduler_step_epochs, "multiply the learning rate by scheduler_gamma every this many epochs"),
      Bind("train.scheduler_gamma", &TrainConfig::scheduler_gamma, "learning-rate decay factor"),
      Bind("train.seed", &TrainConfig::seed, "seed of initialisation, shuffling, augmentation and noise"),
      Bind("train.threads", &TrainConfig::threads, "LibTorch intra-op threads; 0 = OMP_NUM_THREADS or every core"),
      Bind("train.device", &TrainConfig::device, "cpu | cuda | cuda:N"),
      Bind("train.num_workers", &TrainConfig::num_workers, "data-loading threads"),
      Bind("train.prefetch_batches", &TrainConfig::prefetch_batches, "batches prepared ahead of the training step"),
      Bind("train.channels_last", &TrainConfig::channels_last, "keep weights and activations channels-last (NHWC)"),
      Bind("train.precision", &TrainConfig::precision,
           "arithmetic of the networks' forward and backward: fp32; bf16 (mixed precision: convolutions and matrix "
           "products in bfloat16 under LibTorch's autocast, weights, losses, geometry and Adam in float32; refused "
           "on a CPU without native bfloat16); auto (bf16 where the CPU has it, else fp32)"),
      Bind("train.freeze_depth_steps", &TrainConfig::freeze_depth_steps, "train only the pose network for the first N steps (fine-tuning a pretrained depth network; its weights and batch-norm statistics stay as they are); ada/scat run only the clean branch then, and their ramp starts after"),
      Bind("train.stereo_warmup_steps", &TrainConfig::stereo_warmup_steps,
           "with the stereo frame 's': for the first N steps the depth network learns from the stereo source alone "
           "while the temporal sources train only the pose network (against the detached depth), so that the "
           "baseline sets the depth scale (from scratch, mono + stereo otherwise settles on the pose network's "
           "first, near-zero scale); 0 = off"),
      Bind("train.freeze_batchnorm", &TrainConfig::freeze_batchnorm,
           "keep the depth network's batch-norm layers in inference mode: they normalise with the statistics the "
           "network arrived with and keep them (their scale and shift still train); for fine-tuning on a small set, "
           "whose batch statistics would otherwise replace the pre-training's"),
      Bind("loss.num_scales", &TrainConfig::num_scales, "decoder scales in the loss (1-4)"),
      Bind("loss.automask", &TrainConfig::automask, "auto-masking of static pixels (identity reprojection)"),
      Bind("loss.smoothness_weight", &TrainConfig::smoothness_weight, "edge-aware smoothness weight (divided by 2^scale)"),
      Bind("loss.identity_noise", &TrainConfig::identity_noise, "std of the tie-break noise on identity errors; 0 = none"),
      Bind("loss.silog_lambda", &TrainConfig::silog_lambda, "mode supervised: lambda of the scale-invariant log loss (1 = scale ignored)"),
      Bind("loss.pose_weight", &TrainConfig::pose_weight, "mode supervised: weight of the exact-pose loss (TinyCity poses.txt); > 0 trains a pose network, saved in the checkpoints"),
      Bind("loss.aux_weight", &TrainConfig::aux_weight, "mode supervised with data.aux_root: weight of the auxiliary self-supervised (Monodepth2) loss"),
      Bind("augment.color_jitter_prob", &TrainConfig::color_jitter_prob, "probability of colour jitter (same on all frames)"),
      Bind("augment.brightness", &TrainConfig::brightness, "brightness factor range 1 +- x"),
      Bind("augment.contrast", &TrainConfig::contrast, "contrast factor range 1 +- x"),
      Bind("augment.saturation", &TrainConfig::saturation, "saturation factor range 1 +- x"),
      Bind("augment.hue", &TrainConfig::hue, "hue shift range +- x (turns)"),
      Bind("augment.flip_prob", &TrainConfig::flip_prob, "probability of a horizontal flip"),
      Bind("augment.grayscale_prob", &TrainConfig::grayscale_prob, "probability of grey network inputs (luma)"),
      Bind("augment.channel_shuffle_prob", &TrainConfig::channel_shuffle_prob, "probability of permuting the colour channels"),
      Bind("augment.gamma", &TrainConfig::gamma, "gamma exponent range 1 +- x (0 = off)"),
      Bind("augment.blur_prob", &TrainConfig::blur_prob, "probability of a Gaussian blur"),
      Bind("augment.blur_sigma_max", &TrainConfig::blur_sigma_max, "largest blur sigma, pixels (drawn from 0.3)"),
      Bind("augment.noise_prob", &TrainConfig::noise_prob, "probability of additive Gaussian noise"),
      Bind("augment.noise_std_max", &TrainConfig::noise_std_max, "largest noise sigma (of 1)"),
      Bind("da.corruptions", &TrainConfig::da_corruptions, "mode da: corruptions drawn per sample, 'all' or a comma list of KITTI-C names"),
      Bind("da.severities", &TrainConfig::da_severities, "mode da: severities drawn per sample (as scat-eval --severities: 'all', '1-5', '1,3,5')"),
      Bind("da.probability", &TrainConfig::da_probability, "mode da: probability that a sample's inputs are corrupted"),
      Bind("scat.epsilon", &TrainConfig::epsilon, "L2 norm of the adversarial perturbation per frame at 640x192x3 (scaled by sqrt(pixels/122880))"),
      Bind("scat.kappa", &TrainConfig::scat_kappa, "mode scat with scat.sdn: skip-connection scale of the depth decoder"),
      Bind("scat.sdn", &TrainConfig::sdn, "mode scat: scaling depth network (kappa = scat.kappa instead of model.kappa)"),
      Bind("scat.buffer", &TrainConfig::buffer, "mode scat: perturb part of the batch with historical generators"),
      Bind("scat.projection", &TrainConfig::projection, "mode scat: PCGrad-project the adversarial gradient when its cosine with the clean one is negative"),
      Bind("scat.ramp", &TrainConfig::ramp, "mode scat: ramp the adversarial weight linearly from 0 over scat.ramp_steps"),
      Bind("scat.ramp_steps", &TrainConfig::ramp_steps, "length of the warm-up ramp in steps"),
      Bind("scat.adversarial_weight", &TrainConfig::adversarial_weight, "weight of the adversarial loss term (after the ramp)"),
      Bind("scat.buffer_size", &TrainConfig::buffer_size, "generator snapshots kept (oldest dropped)"),
      Bind("scat.buffer_push_every_steps", &TrainConfig::buffer_push_every_steps, "push the current generator every this many steps; 0 = at each epoch end"),
      Bind("scat.buffer_samples", &TrainConfig::buffer_samples, "historical generators drawn per step (j)"),
      Bind("scat.history_fraction", &TrainConfig::history_fraction, "share of the adversarial batch perturbed by historical generators (split evenly)"),
      Bind("scat.generator", &TrainConfig::generator, "noise (g(z), the paper) | image (g(z, x), image-conditioned)"),
      Bind("scat.generator_channels", &TrainConfig::generator_channels, "hidden width of the generator's 1x1 convolutions"),
      Bind("scat.generator_lr", &TrainConfig::generator_lr, "Adam learning rate of the generator (gradient ascent)"),
      Bind("scat.random_probe_every_steps", &TrainConfig::random_probe_every_steps, "every N steps, also the adversarial loss under white noise of norm epsilon (log: loss_random, adv_over_random); 0 = off"),
      Bind("scat.probe_depth_error", &TrainConfig::probe_depth_error, "the probe also logs the median-scaled abs_rel of the depth under each family, the generator and clean inputs against the data's depth ground truth (TinyCity); loads that ground truth"),
      Bind("scat.probe_noise", &TrainConfig::probe_noise, "noise families the probe also measures, comma-separated: white grey shift low8 low32 gradient (log: probe_<family>_over_random)"),
      Bind("output.dir", &TrainConfig::output_dir, "run folder: last.ckpt, best.ckpt, log.jsonl, loss.png, config.yaml"),
      Bind("output.checkpoint_every_steps", &TrainConfig::checkpoint_every_steps, "also write last.ckpt every this many steps; 0 = at epoch ends only"),
      Bind("output.checkpoint_min_interval_s", &TrainConfig::checkpoint_min_interval_s, "skip an epoch-end last.ckpt written less than this many seconds after the previous one (small data sets end an epoch every few steps); 0 = at every epoch end"),
      Bind("output.log_every_steps", &TrainConfig::log_every_steps, "steps between progress lines and log.jsonl entries"),
      Bind("output.best_metric", &TrainConfig::best_metric, "validation metric that picks best.ckpt: abs_rel sq_rel rmse rmse_log (lower) or a1 a2 a3 (higher)"),
      Bind("output.plot", &TrainConfig::plot, "draw loss.png at the end"),
      Bind("dist.timeout_seconds", &TrainConfig::dist_timeout_seconds, "data-parallel runs (RANK/WORLD_SIZE or --nproc): how long a rank waits for its peers to meet and for each collective (rank 0's validation included) before it fails with UNAVAILABLE"),
      Bind("dist.bucket_mb", &TrainConfig::dist_bucket_mb, "data-parallel runs: gradients are averaged over the ranks in flat buckets of about this many MiB (one Gloo all-reduce each)"),
      Bind("dist.overlap", &TrainConfig::dist_overlap, "data-parallel runs, modes baseline and supervised: start each gradient bucket's all-reduce as soon as backward() has computed it (PyTorch DDP's overlap) instead of all after backward(); the result is the same to the bit"),
      Bind("dist.check_every_steps", &TrainConfig::dist_check_every_steps, "data-parallel runs: compare the ranks' weights (sum and sum of squares) every this many steps and stop with INTERNAL if they differ; 0 = never"),
  };
}

}  // namespace

const scat::OptionTable<TrainConfig>& TrainOptions() {
  static const auto* table = new scat::OptionTable<TrainConfig>("scat-train", Options());
  return *table;
}

Status SetOption(TrainConfig* config, const std::string& key, const std::string& value) {
  return TrainOptions().Set(config, key, value);
}

Status ApplyOverride(TrainConfig* config, const std::string& assignment) {
  return TrainOptions().ApplyOverride(config, assignment);
}

Status LoadConfigYaml(TrainConfig* config, const std::string& yaml_text) { return TrainOptions().ApplyYaml(config, yaml_text); }

Status LoadConfigFile(TrainConfig* config, const std::string& path) {
  ASSIGN_OR_RETURN(auto text, ReadFile(path));
  Status s = LoadConfigYaml(config, text);
  if (!s.ok()) return Status(s.code(), path + ": " + s.message());
  return Status::Ok();
}

StatusOr<Precision> TrainingPrecision(const TrainConfig& c) {
  if (c.precision == "bf16" && c.device.rfind("cuda", 0) == 0) return Precision::kBFloat16;
  auto p = ParsePrecision(c.precision);
  if (!p.ok()) return Status(p.status().code(), "train.precision: " + p.status().message());
  return *p;
}

Status ValidateConfig(const TrainConfig& c) {
  auto bad = [](const std::string& m) { return InvalidArgumentError(m); };
  if (c.dist_timeout_seconds < 1) return bad("dist.timeout_seconds must be at least 1");
  if (c.dist_bucket_mb < 1) return bad("dist.bucket_mb must be at least 1");
  if (c.dist_check_every_steps < 0) return bad("dist.check_every_steps must not be negative");
  if (c.width < 64 || c.width % 32 != 0 || c.height < 64 || c.height % 32 != 0) {
    return bad("model.width and model.height must be multiples of 32, at least 64 (got " + std::to_string(c.width) + "x" +
               std::to_string(c.height) + ")");
  }
  if (auto p = TrainingPrecision(c); !p.ok()) return p.status();
  if (c.num_layers != 18 && c.num_layers != 34 && c.num_layers != 50) return bad("model.num_layers must be 18, 34 or 50");
  if (c.kappa_form != "constant" && c.kappa_form != "per_level") return bad("model.kappa_form must be constant or per_level");
  if (!(c.kappa > 0)) return bad("model.kappa must be positive");
  if (c.data_source != "kitti" && c.data_source != "video") return bad("data.source must be kitti or video");
  if (c.val_gt != "annotated" && c.val_gt != "velodyne") return bad("data.val_gt must be annotated or velodyne");
  if (c.mode != "baseline" && c.mode != "da" && c.mode != "ada" && c.mode != "scat" && c.mode != "supervised") {
    return bad("train.mode '" + c.mode + "' is not one of baseline, da, ada, scat, supervised");
  }
  if (c.mode == "supervised" && c.data_source != "kitti") return bad("train.mode supervised needs data.source kitti (depth ground truth)");
  if (!(c.silog_lambda >= 0 && c.silog_lambda <= 1)) return bad("loss.silog_lambda must be in [0, 1]");
  if (!(c.pose_weight >= 0)) return bad("loss.pose_weight must be >= 0");
  if (!(c.pose_translation_gain > 0)) return bad("model.pose_translation_gain must be > 0");
  if (c.pose_weight > 0 && c.mode != "supervised") return bad("loss.pose_weight is for mode supervised (exact poses)");
  if (!c.aux_root.empty() && c.mode != "supervised") return bad("data.aux_root is for mode supervised");
  if (!(c.aux_weight >= 0)) return bad("loss.aux_weight must be >= 0");
  if (!(c.da_probability >= 0 && c.da_probability <= 1)) return bad("da.probability must be in [0, 1]");
  for (double p : {c.grayscale_prob, c.channel_shuffle_prob, c.blur_prob, c.noise_prob})
    if (!(p >= 0 && p <= 1)) return bad("augment.grayscale_prob, channel_shuffle_prob, blur_prob and noise_prob must be in [0, 1]");
  if (!(c.gamma >= 0 && c.gamma < 1)) return bad("augment.gamma must be in [0, 1)");
  if (!(c.blur_sigma_max >= 0.3 && c.blur_sigma_max <= 10)) return bad("augment.blur_sigma_max must be in [0.3, 10]");
  if (!(c.noise_std_max >= 0 && c.noise_std_max <= 1)) return bad("augment.noise_std_max must be in [0, 1]");
  if (!(c.epsilon >= 0)) return bad("scat.epsilon must be >= 0");
  if (!(c.scat_kappa > 0)) return bad("scat.kappa must be positive");
  if (c.ramp_steps < 1 || c.buffer_size < 1 || c.buffer_samples < 0 || c.buffer_push_every_steps < 0) {
    return bad("scat.ramp_steps and scat.buffer_size must be >= 1, scat.buffer_samples and scat.buffer_push_every_steps >= 0");
  }
  if (!(c.history_fraction >= 0 && c.history_fraction < 1)) return bad("scat.history_fraction must be in [0, 1)");
  if (c.random_probe_every_steps < 0) return bad("scat.random_probe_every_steps must be >= 0");
  if (c.probe_depth_error && (c.random_probe_every_steps == 0 || (c.mode != "ada" && c.mode != "scat"))) {
    return bad("scat.probe_depth_error needs scat.random_probe_every_steps > 0 in mode ada or scat");
  }
  if (auto families = adversarial::ParseProbeNoise(c.probe_noise); !families.ok()) {
    return bad("scat.probe_noise: " + families.status().message());
  }
  if (!(c.adversarial_weight >= 0) || !(c.generator_lr > 0) || c.generator_channels < 1) {
    return bad("scat.adversarial_weight must be >= 0, scat.generator_lr > 0, scat.generator_channels >= 1");
  }
  if (c.generator != "noise" && c.generator != "image") return bad("scat.generator must be noise or image");
  if (c.batch_size < 1 || c.epochs < 1 || c.num_workers < 1 || c.prefetch_batches < 1) {
    return bad("train.batch_size, train.epochs, train.num_workers and train.prefetch_batches must be at least 1");
  }
  if (c.max_steps < 0 || c.checkpoint_every_steps < 0 || c.log_every_steps < 1 || c.threads < 0) {
    return bad("train.max_steps, output.checkpoint_every_steps, train.threads must be >= 0 and output.log_every_steps >= 1");
  }
  if (c.num_scales < 1 || c.num_scales > 4) return bad("loss.num_scales must be 1 to 4");
  if (c.time_limit_minutes < 0) return bad("train.time_limit_minutes must be >= 0");
  if (!(c.checkpoint_min_interval_s >= 0)) return bad("output.checkpoint_min_interval_s must be >= 0");
  if (c.freeze_depth_steps < 0) return bad("train.freeze_depth_steps must be >= 0");
  if (c.frame_cache_mb < 0) return bad("data.frame_cache_mb must be >= 0");
  if (!(c.learning_rate > 0) || c.scheduler_step_epochs < 1) return bad("train.learning_rate must be > 0 and scheduler_step_epochs >= 1");
  if (!(c.min_depth > 0) || !(c.max_depth > c.min_depth)) return bad("need 0 < model.min_depth < model.max_depth");
  static const std::set<std::string> metrics = {"abs_rel", "sq_rel", "rmse", "rmse_log", "a1", "a2", "a3"};
  if (!metrics.count(c.best_metric)) return bad("output.best_metric '" + c.best_metric + "' is not a depth metric");
  ASSIGN_OR_RETURN(const auto ids, ParseFrameIds(c.frame_ids));
  if (!(c.stereo_baseline > 0)) return bad("data.stereo_baseline must be > 0");
  if (c.stereo_warmup_steps < 0) return bad("train.stereo_warmup_steps must be >= 0");
  if (c.stereo_warmup_steps > 0 && c.mode == "supervised") {
    return bad("train.stereo_warmup_steps is for the self-supervised modes, not supervised");
  }
  if (c.stereo_warmup_steps > 0 && !HasStereoFrame(ids)) {
    return bad("train.stereo_warmup_steps needs the stereo frame 's' in data.frame_ids");
  }
  if (c.freeze_depth_steps > 0 && !TrainsPoseNetwork(c, ids)) {
    return bad("train.freeze_depth_steps trains only the pose network, and this run has none (mode supervised without loss.pose_weight, or no "
               "temporal frame in data.frame_ids)");
  }
  return Status::Ok();
}

std::string ScheduleWarning(const TrainConfig& config, int64_t batches_per_epoch, int64_t total_steps) {
  const int64_t decay_steps = batches_per_epoch * config.scheduler_step_epochs;
  if (!(config.scheduler_gamma < 1) || decay_steps >= 1000 || total_steps <= 3 * decay_steps) return "";
  return fmt::format(
      "train.scheduler_step_epochs {} is {} steps at {} batches per epoch: the learning rate falls {:g}x every {} steps, to "
      "{:.3g} of its start by step {} of {}; raise train.scheduler_step_epochs for a small training set",
      config.scheduler_step_epochs, decay_steps, batches_per_epoch, 1 / config.scheduler_gamma, decay_steps,
      std::pow(config.scheduler_gamma, 3), 3 * decay_steps, total_steps);
}

bool TrainsPoseNetwork(const TrainConfig& config, const std::vector<int>& frame_ids) {
  return (config.mode != "supervised" || config.pose_weight > 0 || !config.aux_root.empty()) &&
         HasTemporalSource(frame_ids);
}

nlohmann::json ConfigToJson(const TrainConfig& config) { return TrainOptions().ToJson(config); }

StatusOr<TrainConfig> ConfigFromJson(const nlohmann::json& j) {
  TrainConfig c;
  RETURN_IF_ERROR(TrainOptions().FromJson(&c, j));
  return c;
}

std::string ConfigToYaml(const TrainConfig& config) { return TrainOptions().ToYaml(config); }

double EffectiveKappa(const TrainConfig& c) { return c.mode == "scat" && c.sdn ? c.scat_kappa : c.kappa; }

nlohmann::json AdversarialSummary(const TrainConfig& c) {
  const bool scat = c.mode == "scat";
  return {{"mode", c.mode},
          {"epsilon_640x192", c.epsilon},
          {"epsilon", adversarial::EpsilonAt(c.epsilon, c.width, c.height)},
          {"kappa", EffectiveKappa(c)},
          {"components",
           {{"sdn", scat && c.sdn}, {"buffer", scat && c.buffer}, {"projection", scat && c.projection}, {"ramp", scat && c.ramp}}},
          {"buffer",
           {{"size", c.buffer_size},
            {"push_every_steps", c.buffer_push_every_steps},
            {"samples", c.buffer_samples},
            {"history_fraction", c.history_fraction}}},
          {"ramp_steps", c.ramp_steps},
          {"adversarial_weight", c.adversarial_weight},
          {"generator", {{"kind", c.generator}, {"channels", c.generator_channels}, {"lr", c.generator_lr}}}};
}

namespace {
constexpr long kMaxFrameOffset = 1000;  // far from kStereoFrameId; real offsets are a few frames
}  // namespace

StatusOr<std::vector<int>> ParseFrameIds(const std::string& text) {
  std::vector<int> ids;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "s") {
      if (HasStereoFrame(ids)) {
        return InvalidArgumentError("data.frame_ids names the stereo frame 's' twice");
      }
      ids.push_back(kStereoFrameId);
      continue;
    }
    char* end = nullptr;
    long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0') return InvalidArgumentError("data.frame_ids: '" + item + "' is not an integer or 's'");
    if (v < -kMaxFrameOffset || v > kMaxFrameOffset) {
      return InvalidArgumentError("data.frame_ids: offset " + item + " is beyond ±" + std::to_string(kMaxFrameOffset));
    }
    ids.push_back(static_cast<int>(v));
  }
  if (ids.size() < 2 || ids[0] != 0) {
    return InvalidArgumentError("data.frame_ids must start with 0 and name at least one source frame (got '" + text + "')");
  }
  return ids;
}

}  // namespace scat::train
