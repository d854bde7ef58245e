// The adversarial training modes (REFERENCE §1):
//
//   ada   the current generator perturbs every sample; adversarial weight constant; no
//         surgery; κ = model.kappa
//   scat  + SDN (κ = scat.kappa, applied when the trainer builds the depth network), the
//         history buffer, the PCGrad projection and the warm-up ramp, each switchable
//
// One step on a batch (B samples, F frames each):
//   1. clean branch: SelfSupervisedForward(network inputs) → L_clean; backward → g_clean (θ).
//   2. perturbation: each sample gets one generator (the current one, or for a share
//      scat.history_fraction of the batch one of j snapshots drawn from the buffer, split
//      evenly); every frame of the sample gets its own z ~ N(0, 1), δ = g(z [, x]) and
//      Ĩ = ProjectPerturbation(x, δ, ε) (‖Ĩ − x‖₂ = ε per frame).
//   3. adversarial branch: SelfSupervisedForward(Ĩ), warping the clean sources onto the
//      clean target → L_adv; backward → g_adv (θ) and ∇φ L_adv (current generator). What the
//      loss derives from the clean frames alone (target statistics, identity errors with
//      their tie-break noise, camera rays) is the clean branch's (LossShared).
//   4. c = cos(g_clean, g_adv), every step (two backward passes, not three), into the
//      histogram; with projection on and c < 0, g_adv ← PCGrad(g_adv, g_clean).
//   5. θ ← Adam(g_clean + w·g_adv), w = scat.adversarial_weight · min(1, step / ramp_steps)
//      (ramp on) — the gradient of L_p = L_clean + w·L_adv.
//   6. φ ← Adam(−∇φ L_adv): gradient ascent on the adversarial branch's loss (its
//      photometric term plus the 1e-3 smoothness term of the same backward pass).
//   7. buffer on: the current generator is pushed every scat.buffer_push_every_steps steps,
//      or at each epoch end when that is 0 (the paper).
//
// Probe (scat.random_probe_every_steps = N > 0): on steps N, 2N, ... (the ones a log line
// with output.log_every_steps = N shows), between 3 and 5, the
// adversarial loss is measured once more with δ = white Gaussian noise projected to the same
// ε (no gradient; batch-norm statistics restored afterwards), so the log shows whether the
// generator finds harder noise than chance: loss_random and adv_over_random = L_adv / L_random,
// and random_over_clean = L_random / L_clean (how much noise of this norm hurts at all).
// scat.probe_noise adds the other reference families of probe_noise.h at the same weights and
// ε: probe_<family>_over_random = L_family / L_random ("gradient" costs one more backward).
//
// Checkpoint state ("train." prefix added by the trainer): adam.*, generator_adam.*,
// scat.generator.*, scat.history.*, scat.step, scat.cos_hist.
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "core/checkpoint/module_state.h"
#include "core/io/file.h"
#include "core/loss/photometric.h"
#include "trainer/adversarial/cosine_histogram.h"
#include "trainer/adversarial/generator_history.h"
#include "trainer/adversarial/gradient_surgery.h"
#include "trainer/adversarial/noise_generator.h"
#include "trainer/adversarial/perturbation.h"
#include "trainer/adversarial/probe_noise.h"
#include "trainer/train/mode.h"
#include "trainer/train/optimizer_state.h"
#include "trainer/train/self_supervised.h"

namespace scat::train {
namespace {

namespace adv = scat::adversarial;

constexpr const char* kGenerator = "scat.generator.";
constexpr const char* kHistory = "scat.history.";

struct Components {
  bool buffer = false, projection = false, ramp = false;
};

Components ComponentsOf(const TrainConfig& c) {
  if (c.mode != "scat") return {};
  return {c.buffer, c.projection, c.ramp};
}

adv::NoiseGenerator MakeGenerator(const TrainConfig& c, const torch::Device& device) {
  adv::NoiseGeneratorOptions o;
  o.hidden = c.generator_channels;
  o.image_conditioned = c.generator == "image";
  adv::NoiseGenerator g(o);
  g->to(device);
  return g;
}

adv::GradientList Gradients(const std::vector<torch::Tensor>& params) {
  adv::GradientList g;
  g.reserve(params.size());
  for (const auto& p : params) g.push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
  return g;
}

class AdversarialMode : public TrainingMode {
 public:
  AdversarialMode(ModeContext c, std::vector<std::string> probe_families)
      : c_(std::move(c)),
        parts_(ComponentsOf(c_.config)),
        loss_options_(LossOptionsOf(c_.config)),
        compute_(NetworkComputeOf(c_.config)),
        epsilon_(adv::EpsilonAt(c_.config.epsilon, c_.config.width, c_.config.height)),
        theta_(NetworkParameters(c_.depth, c_.pose)),
        adam_(theta_, torch::optim::AdamOptions(c_.config.learning_rate)),
        generator_(MakeGenerator(c_.config, c_.device)),
        generator_adam_(generator_->parameters(), torch::optim::AdamOptions(c_.config.generator_lr)),
        history_(c_.config.buffer_size),
        probe_families_(std::move(probe_families)) {
    if (c_.config.channels_last) {
      ToChannelsLast(*c_.depth);
      if (c_.pose) ToChannelsLast(*c_.pose);
    }
    spdlog::info("{} mode: epsilon {:.2f} at {}x{} ({} at 640x192), kappa {}, buffer {}, projection {}, ramp {}", c_.config.mode,
                 epsilon_, c_.config.width, c_.config.height, c_.config.epsilon, EffectiveKappa(c_.config), parts_.buffer,
                 parts_.projection, parts_.ramp);
  }

  std::string name() const override { return c_.config.mode; }

  StatusOr<StepStats> Step(const Batch& batch) override {
    StepStats stats;
    try {
      const bool depth_frozen = step_ < c_.config.freeze_depth_steps;
      PrepareDepthNetwork(c_.depth, c_.config, depth_frozen);
      if (c_.pose) c_.pose->train();
      const auto t0 = std::chrono::steady_clock::now();
      const bool stereo_warmup = step_ < c_.config.stereo_warmup_steps;
      if (c_.config.stereo_warmup_steps > 0) stats.extra["stereo_warmup"] = stereo_warmup ? 1.0 : 0.0;
      auto clean = SelfSupervisedForward(c_.depth, c_.pose, batch.frames_aug, batch, c_.frame_ids, loss_options_, compute_,
                                         stereo_warmup);
      ASSIGN_OR_RETURN(const double loss_clean, MeanOverRanks(c_, clean.loss.total.item<double>()));
      const bool probing = c_.config.random_probe_every_steps > 0 && (step_ + 1) % c_.config.random_probe_every_steps == 0;
      const double clean_photometric = probing ? MeanMinReprojection(clean.loss) : 0.0;
      stats.forward_s = SecondsSince(t0);
      if (!std::isfinite(loss_clean)) return FailedPreconditionError("the clean loss is not finite; step skipped");
      auto t1 = std::chrono::steady_clock::now();
      adam_.zero_grad();
      clean.loss.total.backward();
      if (depth_frozen) return PoseWarmUpStep(clean, loss_clean, t1, stats);
      if (probing && c_.config.probe_depth_error) {  // the clean branch's own depth, before the update
        ASSIGN_OR_RETURN(stats.extra["probe_clean_abs_rel"], adv::BatchAbsRel(clean.disparities[0], batch.depth_gt));
      }
      // The clean frames' target statistics, identity errors and rays serve the adversarial branch too.
      std::shared_ptr<const loss::LossShared> clean_frames = clean.loss.shared;
      clean = {};
      adv::GradientList g_clean = Gradients(theta_);
      if (c_.collective) RETURN_IF_ERROR(c_.collective->Average(g_clean));
      adam_.zero_grad();
      generator_adam_.zero_grad();
      stats.backward_s = SecondsSince(t1);

      auto t2 = std::chrono::steady_clock::now();
      int from_current = 0;
      double delta_rms = 0;
      torch::Tensor perturbed = Perturb(batch.frames_aug, &from_current, &delta_rms);
      auto adversarial = SelfSupervisedForward(c_.depth, c_.pose, perturbed, batch, c_.frame_ids, loss_options_, compute_,
                                               stereo_warmup, std::move(clean_frames));
      ASSIGN_OR_RETURN(const double loss_adv, MeanOverRanks(c_, adversarial.loss.total.item<double>()));
      if (probing && c_.config.probe_depth_error) {
        ASSIGN_OR_RETURN(stats.extra["probe_generator_abs_rel"], adv::BatchAbsRel(adversarial.disparities[0], batch.depth_gt));
      }
      stats.forward_s += SecondsSince(t2);
      if (!std::isfinite(loss_adv)) {
        adam_.zero_grad();
        return FailedPreconditionError("the adversarial loss is not finite; step skipped");
      }
      auto t3 = std::chrono::steady_clock::now();
      adversarial.loss.total.backward();
      adversarial = {};
      perturbed = torch::Tensor();
      adv::GradientList g_adv = Gradients(theta_);
      if (c_.collective) RETURN_IF_ERROR(c_.collective->Average(g_adv));
      stats.backward_s += SecondsSince(t3);
      if (probing) {
        const auto tp = std::chrono::steady_clock::now();
        ASSIGN_OR_RETURN(const ProbeLosses probe, MeasureProbe(batch, stereo_warmup));
        const double loss_random = probe.losses.at("white");
        stats.extra["loss_random"] = loss_random;
        stats.extra["adv_over_random"] = loss_adv / loss_random;
        stats.extra["random_over_clean"] = loss_random / loss_clean;
        for (const auto& [family, loss] : probe.losses) {
          if (family != "white") stats.extra["probe_" + family + "_over_random"] = loss / loss_random;
        }
        for (const auto& [family, abs_rel] : probe.abs_rel) stats.extra["probe_" + family + "_abs_rel"] = abs_rel;
        // The photometric term (mean over scales of the per-pixel minimum) clean and under
        // white noise, and its ceiling with auto-masking: the identity errors' minimum, which
        // no δ can push the minimum above.
        stats.extra["probe_clean_photometric"] = clean_photometric;
        stats.extra["probe_white_photometric"] = probe.photometric.at("white");
        if (loss_options_.automask) stats.extra["probe_identity_ceiling"] = IdentityCeiling(batch);
        stats.extra["probe_s"] = SecondsSince(tp);
      }

      auto t4 = std::chrono::steady_clock::now();
      adv::SurgeryResult surgery;
      if (parts_.projection) {
        surgery = adv::ProjectConflicting(&g_adv, g_clean);
      } else {
        surgery.cosine = adv::Cosine(g_adv, g_clean);
      }
      cosines_.Add(surgery.cosine);
      const double w = AdversarialWeight();
      {
        torch::NoGradGuard no_grad;
        for (size_t i = 0; i < theta_.size(); ++i) theta_[i].mutable_grad() = g_clean[i].add(g_adv[i], w);
      }
      adam_.step();
      RETURN_IF_ERROR(AverageGeneratorGradients(&from_current));
      if (from_current > 0) {
        torch::NoGradGuard no_grad;
        for (auto& p : generator_->parameters()) {
          if (p.grad().defined()) p.mutable_grad().neg_();
        }
        generator_adam_.step();
      }
      ++step_;
      if (parts_.buffer && c_.config.buffer_push_every_steps > 0 && step_ % c_.config.buffer_push_every_steps == 0) {
        history_.Push(generator_);
      }
      stats.optimizer_s = SecondsSince(t4);

      stats.loss = loss_clean + w * loss_adv;
      stats.extra["loss_clean"] = loss_clean;
      stats.extra["loss_adv"] = loss_adv;
      stats.extra["grad_cos"] = surgery.cosine;
      stats.extra["grad_cos_mean"] = cosines_.mean();
      stats.extra["projected"] = surgery.projected ? 1.0 : 0.0;
      stats.extra["adv_weight"] = w;
      stats.extra["delta_rms"] = delta_rms;
      stats.extra["buffer_size"] = static_cast<double>(history_.size());
      if (c_.config.freeze_depth_steps > 0) stats.extra["depth_frozen"] = 0.0;
    } catch (const c10::Error& e) {
      return InternalError(std::string("training step failed: ") + e.what_without_backtrace());
    }
    return stats;
  }

  void SetLearningRate(double lr) override { train::SetLearningRate(&adam_, lr); }

  void CollectState(NamedTensors* out) const override {
    CollectAdamState(adam_, "adam", out);
    CollectAdamState(generator_adam_, "generator_adam", out);
    for (auto& [n, t] : scat::CollectState(*generator_, kGenerator)) out->emplace_back(n, t);
    history_.Collect(kHistory, generator_, out);
    out->emplace_back("scat.step", torch::tensor(step_, torch::kLong));
    out->emplace_back("scat.cos_hist", cosines_.State());
  }

  Status LoadState(const NamedTensors& in) override {
    torch::Tensor step, hist;
    for (const auto& [n, t] : in) {
      if (n == "scat.step") step = t;
      if (n == "scat.cos_hist") hist = t;
    }
    if (!step.defined() || !hist.defined()) {
      return FailedPreconditionError("the checkpoint holds no " + c_.config.mode + " state (scat.step, scat.cos_hist)");
    }
    RETURN_IF_ERROR(scat::LoadState(*generator_, in, kGenerator));
    RETURN_IF_ERROR(history_.Load(kHistory, in, generator_));
    RETURN_IF_ERROR(cosines_.Load(hist));
    RETURN_IF_ERROR(LoadAdamState(&adam_, "adam", in));
    RETURN_IF_ERROR(LoadAdamState(&generator_adam_, "generator_adam", in));
    step_ = step.item<int64_t>();
    return Status::Ok();
  }

  void OnEpochEnd() override {
    if (parts_.buffer && c_.config.buffer_push_every_steps == 0) history_.Push(generator_);
  }

  Status Finish(const std::string& dir) override {
    if (cosines_.total() == 0) return Status::Ok();
    const std::string base = (std::filesystem::path(dir) / "grad_cos").string();
    RETURN_IF_ERROR(WriteFileAtomic(base + ".json", cosines_.ToJson().dump(2) + "\n"));
    const std::string title = c_.config.mode + (parts_.projection ? " (PCGrad on)" : " (no projection)");
    RETURN_IF_ERROR(cosines_.WritePng(base + ".png", title));
    spdlog::info("gradient cosine over {} steps: mean {:.3f}, {:.1f}% negative; wrote {}.png", cosines_.total(), cosines_.mean(),
                 100.0 * cosines_.fraction_negative(), base);
    return Status::Ok();
  }

 private:
  // The first train.freeze_depth_steps steps: the clean branch only, and only the pose network
  // moves (as in baseline), so that a fresh pose network does not drag a pretrained depth
  // network around and the adversary starts on sensible poses. The clean gradients are in
  // place.
  StatusOr<StepStats> PoseWarmUpStep(const SelfSupervisedOutput& clean, double loss_clean,
                                     std::chrono::steady_clock::time_point t1, StepStats stats) {
    stats.backward_s = SecondsSince(t1);
    const auto t2 = std::chrono::steady_clock::now();
    DropGradients(*c_.depth);
    RETURN_IF_ERROR(AverageGradientsOverRanks(c_, theta_));
    adam_.step();
    ++step_;
    stats.optimizer_s = SecondsSince(t2);
    stats.loss = loss_clean;
    stats.extra["loss_clean"] = loss_clean;
    stats.extra["depth_frozen"] = 1.0;
    for (size_t s = 0; s < clean.loss.scales.size(); ++s) {
      stats.extra["identity_fraction_" + std::to_string(s)] = clean.loss.scales[s].identity_fraction;
    }
    return stats;
  }

  // Data-parallel: the generator's gradients averaged over the ranks (a rank whose slice had
  // no sample from the current generator contributes zeros), and *from_current the count
  // over all ranks, so that every rank steps the generator when one process would.
  Status AverageGeneratorGradients(int* from_current) {
    if (!c_.collective) return Status::Ok();
    ASSIGN_OR_RETURN(const double mean_count, c_.collective->Mean(static_cast<double>(*from_current)));
    *from_current = static_cast<int>(std::lround(mean_count * c_.collective->world_size()));
    if (*from_current == 0) return Status::Ok();
    std::vector<torch::Tensor> grads;
    for (auto& p : generator_->parameters()) {
      if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
      grads.push_back(p.grad());
    }
    return c_.collective->Average(grads);
  }

  // The adversarial weight: scat.adversarial_weight, ramped linearly over scat.ramp_steps
  // steps counted from the end of the pose and stereo warm-ups.
  double AdversarialWeight() const {
    double w = c_.config.adversarial_weight;
    const int64_t warmup = std::max(c_.config.freeze_depth_steps, c_.config.stereo_warmup_steps);
    const double since = static_cast<double>(step_ - warmup + 1);
    if (parts_.ramp) w *= std::clamp(since / static_cast<double>(c_.config.ramp_steps), 0.0, 1.0);
    return w;
  }

  struct ProbeLosses {
    std::map<std::string, double> losses;       // by family
    std::map<std::string, double> photometric;  // by family: MeanMinReprojection
    std::map<std::string, double> abs_rel;      // by family (scat.probe_depth_error)
  };

  // The adversarial branch's loss with δ from each of the probe's noise families in place of
  // the generator's (every network-seen frame its own draw, projected to ε), at the present
  // weights and without a parameter gradient; the networks' buffers (batch-norm running
  // statistics) are put back as they were after every forward.
  StatusOr<ProbeLosses> MeasureProbe(const Batch& batch, bool stereo_warmup) {
    std::vector<torch::Tensor> buffers, saved;
    for (auto& b : c_.depth->buffers()) buffers.push_back(b);
    if (c_.pose) {
      for (auto& b : c_.pose->buffers()) buffers.push_back(b);
    }
    {
      torch::NoGradGuard no_grad;
      for (auto& b : buffers) saved.push_back(b.clone());
    }
    auto restore = [&] {
      torch::NoGradGuard no_grad;
      for (size_t i = 0; i < buffers.size(); ++i) buffers[i].copy_(saved[i]);
    };
    torch::Tensor gradient;  // ∂L/∂inputs at the clean inputs, for "gradient"
    if (std::find(probe_families_.begin(), probe_families_.end(), "gradient") != probe_families_.end()) {
      auto inputs = batch.frames_aug.detach().clone().requires_grad_(true);
      auto out = SelfSupervisedForward(c_.depth, c_.pose, inputs, batch, c_.frame_ids, loss_options_, compute_, stereo_warmup);
      gradient = torch::autograd::grad({out.loss.total}, {inputs})[0].detach();
      restore();
    }
    torch::NoGradGuard no_grad;
    ProbeLosses losses;
    for (const auto& family : probe_families_) {
      auto inputs = batch.frames_aug.clone();
      for (size_t i = 0; i < c_.frame_ids.size(); ++i) {
        if (c_.frame_ids[i] == kStereoFrameId) continue;
        auto x = inputs.select(1, static_cast<int64_t>(i));
        const auto g = gradient.defined() ? gradient.select(1, static_cast<int64_t>(i)) : torch::Tensor();
        ASSIGN_OR_RETURN(const torch::Tensor delta, adv::ProbeNoise(family, x, g));
        x.copy_(adv::ProjectPerturbation(x, delta, epsilon_).images);
      }
      auto out = SelfSupervisedForward(c_.depth, c_.pose, inputs, batch, c_.frame_ids, loss_options_, compute_, stereo_warmup);
      losses.losses[family] = out.loss.total.item<double>();
      losses.photometric[family] = MeanMinReprojection(out.loss);
      if (c_.config.probe_depth_error) {
        ASSIGN_OR_RETURN(losses.abs_rel[family], adv::BatchAbsRel(out.disparities[0], batch.depth_gt));
      }
      restore();
    }
    return losses;
  }

  // The photometric part of a loss: the per-pixel minimum's mean, averaged over the scales.
  static double MeanMinReprojection(const loss::LossOutput& loss) {
    double sum = 0;
    for (const auto& s : loss.scales) sum += s.min_reprojection.item<double>();
    return loss.scales.empty() ? 0.0 : sum / static_cast<double>(loss.scales.size());
  }

  // The mean over pixels of the minimum identity error of the batch's clean sources against
  // its clean target: with auto-masking, the most the photometric term can reach.
  double IdentityCeiling(const Batch& batch) const {
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> sources;
    for (size_t i = 1; i < c_.frame_ids.size(); ++i) sources.push_back(batch.frames.select(1, static_cast<int64_t>(i)));
    const auto identity = loss::IdentityErrors(loss::PhotometricTarget(batch.frames.select(1, 0)), sources);
    return std::get<0>(identity.min(1)).mean().item<double>();
  }

  // The perturbed network inputs (B, F, 3, H, W); see step 2 above. *from_current: samples
  // the current generator perturbed; *delta_rms: RMS of Ĩ − x per element of the perturbed
  // frames. The stereo frame, which no network sees, stays as it is.
  torch::Tensor Perturb(const torch::Tensor& inputs, int* from_current, double* delta_rms) {
    std::vector<int64_t> seen;
    for (size_t i = 0; i < c_.frame_ids.size(); ++i) {
      if (c_.frame_ids[i] != kStereoFrameId) seen.push_back(static_cast<int64_t>(i));
    }
    if (static_cast<int64_t>(seen.size()) == inputs.size(1)) return PerturbFrames(inputs, from_current, delta_rms);
    const auto keep = torch::tensor(seen, torch::kLong).to(inputs.device());
    return inputs.index_copy(1, keep, PerturbFrames(inputs.index_select(1, keep), from_current, delta_rms));
  }

  torch::Tensor PerturbFrames(const torch::Tensor& inputs, int* from_current, double* delta_rms) {
    const int64_t B = inputs.size(0), F = inputs.size(1);
    // Owners are drawn for the global batch, the same draws on every rank (same RNG state,
    // same history), and this rank keeps its slice: the assignment one process would make.
    const int64_t G = std::max<int64_t>(c_.global_batch, B);
    const int64_t offset = G > B ? c_.batch_offset : 0;
    std::vector<int> global_owner(static_cast<size_t>(G), -1);  // -1: current generator
    if (parts_.buffer && history_.size() > 0) {
      const auto picks = history_.Sample(c_.config.buffer_samples);
      const int64_t n_hist = std::min<int64_t>(G - 1, std::llround(static_cast<double>(G) * c_.config.history_fraction));
      if (!picks.empty() && n_hist > 0) {
        const auto perm = torch::randperm(G, torch::kLong);
        for (int64_t i = 0; i < n_hist; ++i) global_owner[perm[i].item<int64_t>()] = static_cast<int>(picks[i % picks.size()]);
      }
    }
    const std::vector<int> owner(global_owner.begin() + offset, global_owner.begin() + offset + B);
    std::vector<int> groups = {-1};
    for (int o : owner) {
      if (std::find(groups.begin(), groups.end(), o) == groups.end()) groups.push_back(o);
    }
    std::vector<torch::Tensor> parts;
    std::vector<int64_t> order;
    double sq = 0;
    *from_current = 0;
    for (int g : groups) {
      std::vector<int64_t> idx;
      for (int64_t b = 0; b < B; ++b) {
        if (owner[static_cast<size_t>(b)] == g) idx.push_back(b);
      }
      if (idx.empty()) continue;
      const auto index = torch::tensor(idx, torch::kLong).to(inputs.device());
      const int64_t n = static_cast<int64_t>(idx.size());
      const auto x = inputs.index_select(0, index).reshape({n * F, inputs.size(2), inputs.size(3), inputs.size(4)});
      const auto z = torch::randn_like(x);
      torch::Tensor delta;
      if (g < 0) {
        delta = generator_->forward(z, x);
        *from_current = static_cast<int>(n);
      } else {
        delta = history_.Apply(static_cast<size_t>(g), generator_, z, x);
      }
      auto p = adv::ProjectPerturbation(x, delta, epsilon_).images;
      sq += (p.detach() - x).square().sum().item<double>();
      parts.push_back(p.reshape({n, F, inputs.size(2), inputs.size(3), inputs.size(4)}));
      order.insert(order.end(), idx.begin(), idx.end());
    }
    *delta_rms = std::sqrt(sq / static_cast<double>(inputs.numel()));
    const auto stacked = torch::cat(parts, 0);
    const auto inverse = torch::argsort(torch::tensor(order, torch::kLong)).to(inputs.device());
    return stacked.index_select(0, inverse);
  }

  ModeContext c_;
  Components parts_;
  loss::MonodepthLossOptions loss_options_;
  NetworkCompute compute_;  // layout and precision of the networks
  double epsilon_;
  std::vector<torch::Tensor> theta_;
  torch::optim::Adam adam_;
  adv::NoiseGenerator generator_;
  torch::optim::Adam generator_adam_;
  adv::GeneratorHistory history_;
  adv::CosineHistogram cosines_;
  std::vector<std::string> probe_families_;  // "white" first (ParseProbeNoise)
  int64_t step_ = 0;
};

}  // namespace

StatusOr<std::unique_ptr<TrainingMode>> MakeAdversarialMode(ModeContext context) {
  if (context.config.mode != "ada" && context.config.mode != "scat") {
    return InvalidArgumentError("'" + context.config.mode + "' is not an adversarial mode (ada, scat)");
  }
  ASSIGN_OR_RETURN(auto probe_families, adv::ParseProbeNoise(context.config.probe_noise));
  return std::unique_ptr<TrainingMode>(new AdversarialMode(std::move(context), std::move(probe_families)));
}

}  // namespace scat::train
