// The da / ada / scat training modes on a tiny TinyCity set (64x64, R18, one thread), and
// the baseline step's depth and batch-norm freezes: the
// generator ascends, a scat run is finite, changes the generator, fills the buffer and logs
// a cosine per step; ada has no buffer, no projection and no ramp; the state round-trips;
// da corrupts the network inputs only; scat-train writes the histogram and the metadata.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <map>
#include <sstream>

#include "core/checkpoint/checkpoint.h"
#include "core/checkpoint/module_state.h"
#include "core/io/file.h"
#include "core/kitti/split.h"
#include "tests/test_util.h"
#include "trainer/adversarial/noise_generator.h"
#include "trainer/adversarial/perturbation.h"
#include "trainer/data/dataset.h"
#include "trainer/train/mode.h"
#include "trainer/train/self_supervised.h"

namespace scat::train {
namespace {
namespace fs = std::filesystem;

constexpr const char* kDrive = "2000_01_01/2000_01_01_drive_0001_sync";

class AdversarialModeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    torch::set_num_threads(1);
    dir_ = new testing::TempDir();
    auto r = testing::Exec(testing::BinDir() + "/scat-synth --output " + (*dir_ / "data") +
                           " --sequences 1 --frames 8 --width 64 --height 64 --seed 5 --test-fraction 0 --val-fraction 0");
    ASSERT_EQ(r.code, 0) << r.output;
    std::string split;
    for (int f = 1; f <= 6; ++f) split += std::string(kDrive) + " " + std::to_string(f) + " l\n";
    ASSERT_TRUE(WriteFileAtomic(*dir_ / "train.txt", split).ok());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  static TrainConfig Config(const std::string& mode) {
    TrainConfig c;
    c.mode = mode;
    c.width = 64;
    c.height = 64;
    c.batch_size = 2;
    c.seed = 7;
    return c;
  }

  static StatusOr<MonoDataset> Dataset(InputCorruption corruption = {}, std::vector<int> ids = DefaultFrameIds(),
                                       bool depth_gt = false) {
    ASSIGN_OR_RETURN(auto entries, kitti::ReadSplitFile(*dir_ / "train.txt"));
    ASSIGN_OR_RETURN(auto samples, KittiSamples(*dir_ / "data", entries, ids));
    DatasetOptions o;
    o.width = 64;
    o.height = 64;
    o.corruption = std::move(corruption);
    o.load_depth_gt = depth_gt;
    return MonoDataset(std::move(samples), o);
  }

  static Batch MakeBatch(size_t first, std::vector<int> ids = DefaultFrameIds(), bool depth_gt = false) {
    auto ds = Dataset({}, ids, depth_gt);
    EXPECT_TRUE(ds.ok()) << ds.status();
    auto a = ds->Get(first, 0), b = ds->Get(first + 1, 0);
    EXPECT_TRUE(a.ok() && b.ok());
    auto batch = Collate({*a, *b});
    EXPECT_TRUE(batch.ok());
    return *batch;
  }

  struct Nets {
    DepthNet depth{nullptr};
    PoseNet pose{nullptr};
  };
  static Nets MakeNets(const TrainConfig& c) {
    torch::manual_seed(11);
    Architecture a;
    a.width = c.width;
    a.height = c.height;
    a.kappa = EffectiveKappa(c);
    return {DepthNet(a), PoseNet(18)};
  }

  static std::unique_ptr<TrainingMode> MakeMode(const TrainConfig& c, const Nets& nets,
                                                std::vector<int> ids = DefaultFrameIds()) {
    ModeContext ctx;
    ctx.depth = nets.depth;
    ctx.pose = nets.pose;
    ctx.config = c;
    ctx.frame_ids = std::move(ids);
    auto mode = MakeTrainingMode(ctx);
    EXPECT_TRUE(mode.ok()) << mode.status();
    return mode.ok() ? std::move(*mode) : nullptr;
  }

  // A copy of a network's parameters and buffers, in CollectState's order.
  static NamedTensors Snapshot(const torch::nn::Module& m) {
    NamedTensors out;
    for (const auto& [n, t] : CollectState(m, "")) out.emplace_back(n, t.clone());
    return out;
  }

  // Copies: CollectState hands out the live tensors.
  static std::map<std::string, torch::Tensor> State(const TrainingMode& mode) {
    NamedTensors s;
    mode.CollectState(&s);
    std::map<std::string, torch::Tensor> out;
    for (const auto& [n, t] : s) out[n] = t.detach().clone();
    return out;
  }

  static testing::TempDir* dir_;
};
testing::TempDir* AdversarialModeTest::dir_ = nullptr;

TEST_F(AdversarialModeTest, GeneratorAscendsTheAdversarialLossWithTheNetworksFrozen) {
  const TrainConfig c = Config("ada");
  Nets nets = MakeNets(c);
  nets.depth->eval();
  nets.pose->eval();
  for (auto& p : NetworkParameters(nets.depth, nets.pose)) p.set_requires_grad(false);
  const Batch batch = MakeBatch(0);
  torch::manual_seed(3);
  adversarial::NoiseGenerator g;
  // The norm of δ is pinned at ε, so φ can only reshape the noise, and a random depth network
  // is not very sensitive to that: the rise is small (~0.07 % over 10 steps at lr 1e-2, measured)
  // but it is a rise at every single step.
  torch::optim::Adam adam(g->parameters(), torch::optim::AdamOptions(1e-2));
  const auto x = batch.frames_aug.reshape({-1, 3, 64, 64});
  const auto z = torch::randn_like(x);  // fixed noise: the change comes from φ alone
  const double eps = adversarial::EpsilonAt(c.epsilon, 64, 64);
  std::vector<double> losses;
  for (int step = 0; step < 10; ++step) {
    auto perturbed = adversarial::ProjectPerturbation(x, g->forward(z), eps).images.reshape(batch.frames_aug.sizes());
    auto out = SelfSupervisedForward(nets.depth, nets.pose, perturbed, batch, DefaultFrameIds(), LossOptionsOf(c));
    losses.push_back(out.loss.total.item<double>());
    adam.zero_grad();
    (-out.loss.total).backward();
    adam.step();
  }
  EXPECT_GT(losses.back(), losses.front() * 1.0003) << "L_AD did not rise: " << losses.front() << " -> " << losses.back();
  for (size_t i = 1; i < losses.size(); ++i) EXPECT_GT(losses[i], losses[i - 1]) << "step " << i;
}

// scat.random_probe_every_steps: the probe's steps log the adversarial loss under white noise
// of norm ε beside the generator's (and, with scat.probe_noise, under the other reference
// families), and leave the networks exactly as a step without the probe does (no gradient
// from it, batch-norm statistics put back).
TEST_F(AdversarialModeTest, NoiseProbeLogsTheRatiosAndChangesNothing) {
  TrainConfig c = Config("scat");
  const std::vector<std::string> others = {"grey", "shift", "low8", "low32", "gradient"};
  std::map<std::string, torch::Tensor> depth_after[3];
  for (int run : {0, 1, 2}) {
    c.random_probe_every_steps = run == 0 ? 0 : 1;
    c.probe_noise = run == 2 ? "grey,shift,low8,low32,gradient" : "white";
    c.probe_depth_error = run == 2;
    Nets nets = MakeNets(c);
    auto mode = MakeMode(c, nets);
    ASSERT_NE(mode, nullptr);
    torch::manual_seed(21);
    auto stats = mode->Step(MakeBatch(0, DefaultFrameIds(), run == 2));
    ASSERT_TRUE(stats.ok()) << stats.status();
    if (run > 0) {
      ASSERT_TRUE(stats->extra.count("loss_random"));
      const double random = stats->extra["loss_random"];
      EXPECT_GT(random, 0);
      EXPECT_NEAR(stats->extra["adv_over_random"], stats->extra["loss_adv"] / random, 1e-12);
      EXPECT_NEAR(stats->extra["random_over_clean"], random / stats->extra["loss_clean"], 1e-12);
      // A fresh generator's δ is nearly white noise of the same norm: the two losses agree
      // to a few per cent.
      EXPECT_NEAR(stats->extra["adv_over_random"], 1.0, 0.05);
      for (const auto& f : others) EXPECT_EQ(stats->extra.count("probe_" + f + "_over_random"), run == 2 ? 1u : 0u) << f;
    } else {
      EXPECT_FALSE(stats->extra.count("loss_random"));
    }
    if (run == 2) {
      // The loss gradient's direction is harder than chance at the same norm (the reference
      // the generator would have to approach); a fresh network barely depends on its input,
      // so every family's loss stays within a per cent of white noise's (1.0015 and
      // 0.997-0.999 here).
      EXPECT_GT(stats->extra["probe_gradient_over_random"], 1.0);
      for (const auto& f : others) EXPECT_NEAR(stats->extra["probe_" + f + "_over_random"], 1.0, 0.01) << f;
      // With auto-masking the photometric term can never exceed the identity errors' minimum
      // (up to the 1e-5 identity noise), clean or under noise.
      ASSERT_EQ(stats->extra.count("probe_identity_ceiling"), 1u);
      EXPECT_GT(stats->extra["probe_clean_photometric"], 0.0);
      EXPECT_LE(stats->extra["probe_clean_photometric"], stats->extra["probe_identity_ceiling"] + 1e-4);
      EXPECT_LE(stats->extra["probe_white_photometric"], stats->extra["probe_identity_ceiling"] + 1e-4);
      // scat.probe_depth_error: an abs_rel for the clean inputs, the generator and every
      // family, each a plausible error of an untrained network (not 0, not beyond 1).
      for (const std::string f : {"clean", "generator", "white", "grey", "shift", "low8", "low32", "gradient"}) {
        ASSERT_EQ(stats->extra.count("probe_" + f + "_abs_rel"), 1u) << f;
        EXPECT_GT(stats->extra["probe_" + f + "_abs_rel"], 0.01) << f;
        EXPECT_LT(stats->extra["probe_" + f + "_abs_rel"], 1.0) << f;
      }
    }
    for (const auto& [n, t] : Snapshot(*nets.depth)) depth_after[run][n] = t;
  }
  for (int run : {1, 2}) {
    ASSERT_EQ(depth_after[0].size(), depth_after[run].size());
    for (const auto& [n, t] : depth_after[0]) EXPECT_TRUE(torch::equal(t, depth_after[run][n])) << run << " " << n;
  }
}

// train.freeze_depth_steps in scat: those steps run the clean branch only and move only the
// pose network; the ramp starts after them.
TEST_F(AdversarialModeTest, PoseWarmUpStepsMoveOnlyThePoseNetworkAndDelayTheRamp) {
  TrainConfig c = Config("scat");
  c.freeze_depth_steps = 2;
  c.ramp_steps = 4;
  Nets nets = MakeNets(c);
  auto mode = MakeMode(c, nets);
  ASSERT_NE(mode, nullptr);
  auto sum_abs_change = [](const NamedTensors& a, const NamedTensors& b) {
    double d = 0;
    for (size_t i = 0; i < a.size(); ++i) d += (a[i].second - b[i].second).abs().sum().item<double>();
    return d;
  };
  const auto state0 = State(*mode);
  const NamedTensors depth0 = Snapshot(*nets.depth), pose0 = Snapshot(*nets.pose);
  for (int i = 0; i < 2; ++i) {
    auto stats = mode->Step(MakeBatch(static_cast<size_t>(i)));
    ASSERT_TRUE(stats.ok()) << stats.status();
    EXPECT_EQ(stats->extra.at("depth_frozen"), 1.0);
    EXPECT_EQ(stats->extra.count("grad_cos"), 0u) << "no adversarial branch during the warm-up";
    EXPECT_DOUBLE_EQ(stats->loss, stats->extra.at("loss_clean"));
  }
  const NamedTensors depth1 = Snapshot(*nets.depth), pose1 = Snapshot(*nets.pose);
  // Neither the weights nor the batch-norm statistics of the frozen depth network move.
  EXPECT_EQ(sum_abs_change(depth1, depth0), 0.0);
  EXPECT_GT(sum_abs_change(pose1, pose0), 0.0);
  const auto state1 = State(*mode);
  for (const auto& [n, t] : state0) {
    if (n.rfind("scat.generator.", 0) == 0) {
      EXPECT_TRUE(torch::equal(state1.at(n), t)) << n;
    }
  }
  EXPECT_EQ(state1.at("scat.cos_hist").slice(0, 0, 40).sum().item<double>(), 0.0);
  EXPECT_EQ(state1.at("scat.step").item<int64_t>(), 2);

  auto stats = mode->Step(MakeBatch(2));
  ASSERT_TRUE(stats.ok()) << stats.status();
  EXPECT_EQ(stats->extra.at("depth_frozen"), 0.0);
  EXPECT_NEAR(stats->extra.at("adv_weight"), 1.0 / 4, 1e-12) << "the ramp counts from the end of the warm-up";
  EXPECT_GT(sum_abs_change(Snapshot(*nets.depth), depth1), 0.0);
}

// The baseline step's freezes: while train.freeze_depth_steps lasts, nothing of the depth
// network moves, its batch-norm statistics included; with train.freeze_batchnorm its
// statistics never move but its weights (batch-norm scale and shift included) train.
TEST_F(AdversarialModeTest, FrozenDepthAndFrozenBatchNormKeepTheStatistics) {
  auto is_statistic = [](const std::string& n) {
    return n.find("running_") != std::string::npos || n.find("num_batches_tracked") != std::string::npos;
  };
  // Changed tensors of the depth network: {statistics, weights}.
  auto changed = [&](const NamedTensors& a, const NamedTensors& b) {
    std::pair<int, int> n{0, 0};
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].first, b[i].first);
      if (torch::equal(a[i].second, b[i].second)) continue;
      (is_statistic(a[i].first) ? n.first : n.second)++;
    }
    return n;
  };

  TrainConfig c = Config("baseline");
  c.freeze_depth_steps = 1;
  Nets nets = MakeNets(c);
  auto mode = MakeMode(c, nets);
  ASSERT_NE(mode, nullptr);
  auto d0 = Snapshot(*nets.depth);
  int statistics = 0;
  for (const auto& [name, t] : d0) statistics += is_statistic(name);
  const int weights = static_cast<int>(d0.size()) - statistics;
  ASSERT_EQ(statistics, 3 * 20) << "R18: 20 batch-norm layers";
  ASSERT_TRUE(mode->Step(MakeBatch(0)).ok());
  auto d1 = Snapshot(*nets.depth);
  EXPECT_EQ(changed(d0, d1), std::make_pair(0, 0)) << "frozen step";
  ASSERT_TRUE(mode->Step(MakeBatch(1)).ok());
  auto [stats_moved, weights_moved] = changed(d1, Snapshot(*nets.depth));
  EXPECT_EQ(stats_moved, statistics) << "an unfrozen step updates the batch-norm statistics";
  EXPECT_EQ(weights_moved, weights);

  c.freeze_depth_steps = 0;
  c.freeze_batchnorm = true;
  Nets fixed = MakeNets(c);
  auto bn_mode = MakeMode(c, fixed);
  ASSERT_NE(bn_mode, nullptr);
  const auto f0 = Snapshot(*fixed.depth);
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(bn_mode->Step(MakeBatch(static_cast<size_t>(i))).ok());
  const auto f1 = Snapshot(*fixed.depth);
  auto [fixed_stats, fixed_weights] = changed(f0, f1);
  EXPECT_EQ(fixed_stats, 0);
  EXPECT_EQ(fixed_weights, weights);
}

// With the stereo frame: scat steps run, the adversarial ramp starts after the stereo warm-up,
// and the perturbation keeps ‖Ĩ − x‖ = ε per perturbed frame. (That the stereo frame itself is
// left unperturbed is not visible from outside the mode.)
TEST_F(AdversarialModeTest, StereoWarmUpDelaysTheAdversarialRamp) {
  const std::vector<int> ids = {0, -1, 1, kStereoFrameId};
  TrainConfig c = Config("scat");
  c.frame_ids = "0,-1,1,s";
  c.stereo_warmup_steps = 2;
  c.ramp_steps = 2;
  ASSERT_TRUE(ValidateConfig(c).ok());
  Nets nets = MakeNets(c);
  auto mode = MakeMode(c, nets, ids);
  ASSERT_NE(mode, nullptr);
  const double weights[] = {0.0, 0.0, 0.5, 1.0};
  for (int i = 0; i < 4; ++i) {
    auto stats = mode->Step(MakeBatch(static_cast<size_t>(i % 4), ids));
    ASSERT_TRUE(stats.ok()) << stats.status();
    EXPECT_TRUE(std::isfinite(stats->extra.at("loss_adv")));
    EXPECT_DOUBLE_EQ(stats->extra.at("stereo_warmup"), i < 2 ? 1.0 : 0.0);
    EXPECT_NEAR(stats->extra.at("adv_weight"), weights[i], 1e-12) << "step " << i;
    EXPECT_NEAR(stats->extra.at("delta_rms"), adversarial::EpsilonAt(135, 64, 64) / std::sqrt(3 * 64 * 64.0), 1e-3);
  }
}

TEST_F(AdversarialModeTest, ScatStepsAreFiniteChangeTheGeneratorFillTheBufferAndLogCosines) {
  TrainConfig c = Config("scat");
  c.buffer_push_every_steps = 1;
  c.ramp_steps = 4;
  c.buffer_size = 3;
  Nets nets = MakeNets(c);
  EXPECT_DOUBLE_EQ(nets.depth->arch().kappa, 0.7);
  auto mode = MakeMode(c, nets);
  ASSERT_NE(mode, nullptr);
  EXPECT_EQ(mode->name(), "scat");
  const auto before = State(*mode);
  NamedTensors depth_before;
  for (const auto& [n, t] : CollectState(*nets.depth, "")) depth_before.emplace_back(n, t.clone());
  const int steps = 5;
  for (int i = 0; i < steps; ++i) {
    auto stats = mode->Step(MakeBatch(static_cast<size_t>(i % 4)));
    ASSERT_TRUE(stats.ok()) << stats.status();
    EXPECT_TRUE(std::isfinite(stats->loss));
    EXPECT_TRUE(std::isfinite(stats->extra.at("loss_adv")));
    const double cos = stats->extra.at("grad_cos");
    EXPECT_GE(cos, -1.0);
    EXPECT_LE(cos, 1.0);
    EXPECT_NE(cos, 0.0);
    EXPECT_NEAR(stats->extra.at("adv_weight"), std::min(1.0, (i + 1) / 4.0), 1e-12);
    EXPECT_DOUBLE_EQ(stats->extra.at("buffer_size"), std::min(i + 1, 3));
    EXPECT_EQ(stats->extra.at("projected"), cos < 0 ? 1.0 : 0.0) << cos;
    // Per frame ‖Ĩ − x‖ = ε, so the RMS over the batch is ε / sqrt(3·64·64) (clipping aside).
    EXPECT_NEAR(stats->extra.at("delta_rms"), adversarial::EpsilonAt(135, 64, 64) / std::sqrt(3 * 64 * 64.0), 1e-3);
    EXPECT_GT(stats->loss, stats->extra.at("loss_clean"));
  }
  const auto after = State(*mode);
  double generator_change = 0;
  for (const auto& [n, t] : before) {
    if (n.rfind("scat.generator.", 0) == 0) generator_change += (after.at(n) - t).abs().sum().item<double>();
  }
  EXPECT_GT(generator_change, 0.0);
  EXPECT_EQ(after.at("scat.history.count").item<int64_t>(), 3);
  EXPECT_EQ(after.at("scat.step").item<int64_t>(), steps);
  EXPECT_EQ(after.at("scat.cos_hist").slice(0, 0, 40).sum().item<double>(), steps);
  double depth_change = 0;
  for (const auto& [n, t] : CollectState(*nets.depth, "")) {
    for (const auto& [m, u] : depth_before) {
      if (m == n) depth_change += (t - u).abs().sum().item<double>();
    }
  }
  EXPECT_GT(depth_change, 0.0);

  // The state round-trips into a fresh mode.
  Nets other = MakeNets(c);
  auto fresh = MakeMode(c, other);
  NamedTensors saved;
  mode->CollectState(&saved);
  ASSERT_TRUE(fresh->LoadState(saved).ok());
  const auto reloaded = State(*fresh);
  ASSERT_EQ(reloaded.size(), after.size());
  for (const auto& [n, t] : after) EXPECT_TRUE(torch::equal(reloaded.at(n), t)) << n;
  // A baseline checkpoint's state is not a scat state.
  NamedTensors none;
  EXPECT_EQ(fresh->LoadState(none).code(), StatusCode::kFailedPrecondition);
}

TEST_F(AdversarialModeTest, AdaHasNoBufferNoProjectionNoRamp) {
  TrainConfig c = Config("ada");
  c.buffer_push_every_steps = 1;  // ignored outside scat
  Nets nets = MakeNets(c);
  EXPECT_DOUBLE_EQ(nets.depth->arch().kappa, 1.0);
  auto mode = MakeMode(c, nets);
  ASSERT_NE(mode, nullptr);
  for (int i = 0; i < 3; ++i) {
    auto stats = mode->Step(MakeBatch(static_cast<size_t>(i)));
    ASSERT_TRUE(stats.ok()) << stats.status();
    EXPECT_EQ(stats->extra.at("buffer_size"), 0.0);
    EXPECT_EQ(stats->extra.at("projected"), 0.0);
    EXPECT_EQ(stats->extra.at("adv_weight"), 1.0);
    EXPECT_NEAR(stats->loss, stats->extra.at("loss_clean") + stats->extra.at("loss_adv"), 1e-9);
  }
  mode->OnEpochEnd();
  EXPECT_EQ(State(*mode).at("scat.history.count").item<int64_t>(), 0);
}

TEST_F(AdversarialModeTest, DaCorruptsTheNetworkInputsOnly) {
  auto plain = Dataset();
  InputCorruption ic;
  ic.names = {"gaussian_noise"};
  ic.severities = {5};
  auto corrupted = Dataset(ic);
  ASSERT_TRUE(plain.ok() && corrupted.ok());
  auto a = plain->Get(2, 1), b = corrupted->Get(2, 1), b2 = corrupted->Get(2, 1);
  ASSERT_TRUE(a.ok() && b.ok() && b2.ok());
  EXPECT_TRUE(torch::equal(a->frames, b->frames));           // loss targets stay clean
  EXPECT_TRUE(torch::equal(b->frames_aug, b2->frames_aug));  // a function of (seed, epoch, index)
  // Severity-5 Gaussian noise has std 0.38 before clipping: the inputs move a lot.
  const double rms = (b->frames_aug - a->frames_aug).square().mean().sqrt().item<double>();
  EXPECT_GT(rms, 0.15);
  // Each frame has its own noise.
  EXPECT_FALSE(torch::equal(b->frames_aug[0] - a->frames_aug[0], b->frames_aug[1] - a->frames_aug[1]));
  ic.probability = 0;
  auto never = Dataset(ic);
  auto c = never->Get(2, 1);
  EXPECT_TRUE(torch::equal(c->frames_aug, a->frames_aug));
}

TEST_F(AdversarialModeTest, ScatTrainWritesTheCosineHistogramAndDescribesTheModel) {
  const std::string out = *dir_ / "run";
  auto r = testing::Exec(testing::BinDir() + "/scat-train --data " + (*dir_ / "data") + " --output " + out +
                         " --set data.train_split=" + (*dir_ / "train.txt") +
                         " --set train.mode=scat --set model.width=64 --set model.height=64 --set train.batch_size=2"
                         " --set train.max_steps=3 --set train.threads=1 --set train.num_workers=1 --set data.val_split=none"
                         " --set output.plot=false --set output.log_every_steps=1 --set scat.buffer_push_every_steps=2");
  ASSERT_EQ(r.code, 0) << r.output;
  auto hist = ReadFile(out + "/grad_cos.json");
  ASSERT_TRUE(hist.ok()) << hist.status();
  const auto j = nlohmann::json::parse(*hist);
  EXPECT_EQ(j["total"].get<int64_t>(), 3);
  EXPECT_TRUE(fs::exists(out + "/grad_cos.png"));
  auto meta = ReadCheckpointMetadata(out + "/last.ckpt");
  ASSERT_TRUE(meta.ok()) << meta.status();
  EXPECT_EQ(meta->training_mode, "scat");
  EXPECT_DOUBLE_EQ(meta->architecture.kappa, 0.7);
  const auto& a = meta->hyperparameters["adversarial"];
  EXPECT_DOUBLE_EQ(a["kappa"].get<double>(), 0.7);
  EXPECT_NEAR(a["epsilon"].get<double>(), adversarial::EpsilonAt(135, 64, 64), 1e-9);
  EXPECT_EQ(a["buffer"]["push_every_steps"].get<int64_t>(), 2);
  EXPECT_TRUE(a["components"]["projection"].get<bool>());
  // Every logged step carries its cosine.
  auto log = ReadFile(out + "/log.jsonl");
  ASSERT_TRUE(log.ok());
  int with_cos = 0;
  std::stringstream lines(*log);
  for (std::string line; std::getline(lines, line);) {
    auto rec = nlohmann::json::parse(line, nullptr, false);
    if (rec.is_object() && rec.contains("grad_cos")) ++with_cos;
  }
  EXPECT_EQ(with_cos, 3);
}

TEST_F(AdversarialModeTest, UnknownModeAndBadDaSettingsAreRefused) {
  TrainConfig c = Config("magic");
  EXPECT_EQ(ValidateConfig(c).code(), StatusCode::kInvalidArgument);
  c = Config("da");
  c.da_probability = 1.5;
  EXPECT_EQ(ValidateConfig(c).code(), StatusCode::kInvalidArgument);
  const std::string out = *dir_ / "bad_da";
  auto r = testing::Exec(testing::BinDir() + "/scat-train --data " + (*dir_ / "data") + " --output " + out +
                         " --set data.train_split=" + (*dir_ / "train.txt") +
                         " --set train.mode=da --set da.corruptions=fog,smoke --set model.width=64 --set model.height=64"
                         " --set train.batch_size=2 --set train.max_steps=1 --set data.val_split=none 2>&1");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("smoke"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace scat::train
