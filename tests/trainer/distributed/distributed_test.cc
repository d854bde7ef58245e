// Data-parallel training on c10d/Gloo (trainer/train/distributed.h): the collectives between
// two ranks in one process, and real scat-train ranks on loopback: two ranks give the weights
// of one process with the global batch, a resumed two-rank run equals an uninterrupted one,
// and a rank killed with SIGKILL makes the other exit with a clear error instead of hanging.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "core/checkpoint/checkpoint.h"
#include "core/io/file.h"
#include <nlohmann/json.hpp>
#include "tests/test_util.h"
#include "tests/trainer/tiny_training_set.h"
#include "trainer/train/distributed.h"

namespace scat::train {
namespace {
namespace fs = std::filesystem;

DistributedOptions Rank(int rank, int port) {
  DistributedOptions o;
  o.rank = rank;
  o.world_size = 2;
  o.master_port = port;
  o.timeout = std::chrono::seconds(30);
  o.bucket_bytes = 64;  // several buckets for the tensors below
  return o;
}

using Check = std::function<void(bool ok, const std::string& what)>;

// Runs `body` on two ranks that have met on a free loopback port, rank 1 on a thread of its
// own; every failed check is reported with its rank.
void OnTwoRanks(const std::function<void(Collective& c, int rank, const Check& check)>& body) {
  const int port = testing::FreeLoopbackPort();
  auto run = [&](int rank, std::vector<std::string>* failures) {
    auto c = Collective::Connect(Rank(rank, port));
    if (!c.ok()) return failures->push_back(c.status().ToString());
    body(**c, rank, [&](bool ok, const std::string& what) {
      if (!ok) failures->push_back("rank " + std::to_string(rank) + ": " + what);
    });
  };
  std::vector<std::string> f0, f1;
  std::thread other(run, 1, &f1);
  run(0, &f0);
  other.join();
  EXPECT_TRUE(f0.empty()) << f0.front();
  EXPECT_TRUE(f1.empty()) << f1.front();
}

TEST(CollectiveTest, TwoRanksAverageMeanAgreeAndBroadcast) {
  OnTwoRanks([](Collective& c, int rank, const Check& check) {
    // 40 + 3 + 1 floats in 64-byte buckets: the first tensor is a bucket of its own.
    std::vector<torch::Tensor> t = {torch::full({40}, float(rank + 1)), torch::arange(3).to(torch::kFloat) * (rank + 1),
                                    torch::full({1, 1}, rank == 0 ? -1.f : 3.f)};
    check(c.Average(t).ok(), "Average");
    check(torch::allclose(t[0], torch::full({40}, 1.5f)), "bucket 1 is the mean");
    check(torch::allclose(t[1], torch::tensor({0.f, 1.5f, 3.f})), "bucket 2 is the mean");
    check(t[2].item<float>() == 1.f && t[2].sizes() == torch::IntArrayRef({1, 1}), "shape and value kept");
    check(*c.Mean(rank == 0 ? 2.0 : 5.0) == 3.5, "Mean");
    check(*c.Any(rank == 1) && !*c.Any(false), "Any");
    std::vector<torch::Tensor> b = {torch::full({5}, float(rank * 10 + 7)), torch::full({2, 2}, float(rank))};
    check(!*c.Identical(b), "different tensors are not identical");
    check(c.Broadcast(b).ok(), "Broadcast");
    check(torch::equal(b[0], torch::full({5}, 7.f)) && torch::equal(b[1], torch::zeros({2, 2})), "rank 0's values");
    check(*c.Identical(b), "broadcast tensors are identical");
  });
}

// The overlapped averager gives AverageGradients()'s gradients to the bit: a small network
// whose layers span several 64-byte buckets, one layer left out of the loss (no gradient:
// its bucket is reduced by Finish()), each rank with its own input.
TEST(CollectiveTest, OverlappedAveragingEqualsAveragingAfterBackward) {
  OnTwoRanks([](Collective& c, int rank, const Check& check) {
    auto grads_of = [&](bool overlap) {
      torch::nn::Sequential net(torch::nn::Linear(6, 5), torch::nn::Tanh(), torch::nn::Linear(5, 4),
                                torch::nn::Tanh(), torch::nn::Linear(4, 1));
      torch::nn::Linear unused(3, 2);
      std::vector<torch::Tensor> params = net->parameters();
      for (const auto& p : unused->parameters()) params.push_back(p);
      {  // the same weights on both ranks and in both passes (the ranks are threads here:
         // no global random generator), and each rank's own batch
        torch::NoGradGuard no_grad;
        for (size_t k = 0; k < params.size(); ++k) {
          const auto ramp = torch::arange(params[k].numel()).to(torch::kFloat) * 0.37 + static_cast<double>(k);
          params[k].copy_(ramp.sin().view_as(params[k]));
        }
      }
      const auto input = (torch::arange(48).to(torch::kFloat) * 0.11 * (rank + 1)).cos().view({8, 6});
      const torch::Tensor loss = net->forward(input).pow(2).mean();
      if (overlap) {
        GradientAverager averager(&c, params);
        loss.backward();
        check(averager.Finish().ok(), "Finish");
        check(averager.Finish().code() == StatusCode::kFailedPrecondition, "Finish twice is refused");
      } else {
        loss.backward();
        check(c.AverageGradients(params).ok(), "AverageGradients");
      }
      std::vector<torch::Tensor> grads;
      for (const auto& p : params) grads.push_back(p.grad().defined() ? p.grad().clone() : torch::Tensor());
      return grads;
    };
    const auto after = grads_of(false), during = grads_of(true);
    check(after.size() == 8 && during.size() == 8, "8 parameters");
    for (size_t k = 0; k < after.size() && k < during.size(); ++k) {
      check(after[k].defined() == during[k].defined(), "the same gradients are defined");
      if (after[k].defined() && during[k].defined()) check(torch::equal(after[k], during[k]), "bit-equal gradients");
    }
    check(!during[6].defined() && !during[7].defined(), "the unused layer has no gradient");
    // The average is not one rank's own gradient: the ranks' batches differ.
    check(during[0].abs().sum().item<double>() > 0, "a gradient");
  });
}

TEST(CollectiveTest, ARankWhosePeersNeverComeIsUnavailable) {
  DistributedOptions o = Rank(1, testing::FreeLoopbackPort());  // nobody starts rank 0's store
  o.timeout = std::chrono::seconds(2);
  auto c = Collective::Connect(o);
  EXPECT_EQ(c.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(c.status().message().find("rank 1 of 2 could not meet the others at 127.0.0.1:"), std::string::npos)
      << c.status();
  o.rank = 2;
  EXPECT_EQ(Collective::Connect(o).status().message(), "rank 2 is outside 0..1");
}

TEST(CollectiveTest, TorchrunVariablesAreRead) {
  ::unsetenv("WORLD_SIZE");
  EXPECT_EQ(DistributedOptionsFromEnv()->world_size, 1);
  ::setenv("WORLD_SIZE", "4", 1);
  ::setenv("RANK", "3", 1);
  ::setenv("MASTER_ADDR", "10.0.0.2", 1);
  ::setenv("MASTER_PORT", "1234", 1);
  auto o = DistributedOptionsFromEnv();
  ASSERT_TRUE(o.ok()) << o.status();
  EXPECT_EQ(o->rank, 3);
  EXPECT_EQ(o->world_size, 4);
  EXPECT_EQ(o->master_addr, "10.0.0.2");
  EXPECT_EQ(o->master_port, 1234);
  ::setenv("RANK", "4", 1);
  EXPECT_EQ(DistributedOptionsFromEnv().status().message(), "RANK='4' is not a number in 0..3");
  ::unsetenv("RANK");
  EXPECT_EQ(DistributedOptionsFromEnv().status().message(), "WORLD_SIZE is set but RANK is not");
  for (const char* v : {"WORLD_SIZE", "MASTER_ADDR", "MASTER_PORT"}) ::unsetenv(v);
}

std::string Bin(const std::string& name) { return testing::BinDir() + "/" + name; }

class DistributedTrainTest : public testing::TinyTrainingSetTest {
 protected:

  // Stereo-only baseline (no pose network) with the depth network's batch norm frozen and no
  // tie-break noise: nothing in a step depends on how the batch is split, so two ranks with
  // batch 2 of 4 must give one process's batch of 4 up to float rounding.
  static std::string Args(const std::string& out, int steps) {
    return " --data " + (*dir_ / "data") + " --output " + out + " --set data.train_split=" + (*dir_ / "train.txt") +
           " --set data.frame_ids=0,s --set model.width=64 --set model.height=64 --set train.batch_size=4"
           " --set train.epochs=10 --set train.max_steps=" + std::to_string(steps) +
           " --set train.freeze_batchnorm=true --set loss.identity_noise=0 --set train.threads=1"
           " --set train.num_workers=1 --set data.val_split=none --set output.plot=false --set output.log_every_steps=1"
           " --set dist.check_every_steps=1 --set dist.timeout_seconds=60";
  }

  static std::map<std::string, torch::Tensor> Tensors(const std::string& ckpt) {
    auto c = ReadCheckpoint(ckpt);
    EXPECT_TRUE(c.ok()) << c.status();
    std::map<std::string, torch::Tensor> m;
    if (c.ok())
      for (auto& [n, t] : c->tensors) m[n] = t;
    return m;
  }
};

TEST_F(DistributedTrainTest, TwoRanksGiveTheWeightsOfOneProcessWithTheGlobalBatch) {
  const std::string one = *dir_ / "one", two = *dir_ / "two";
  auto a = testing::Exec(Bin("scat-train") + Args(one, 2));
  ASSERT_EQ(a.code, 0) << a.output;
  auto b = testing::Exec(Bin("scat-train") + " --nproc 2" + Args(two, 2));
  ASSERT_EQ(b.code, 0) << b.output;
  EXPECT_NE(b.output.find("[rank 0]"), std::string::npos) << b.output;
  // Rank 0 alone writes the log: one record per step, not one per rank.
  std::ifstream log(two + "/log.jsonl");
  int records = 0;
  for (std::string line; std::getline(log, line);) records += line.find("\"step\"") != std::string::npos;
  EXPECT_EQ(records, 2);

  // Adam's moments are running means of the gradients and their squares: equal up to float
  // rounding (the ranks sum their halves of the batch in another order). The weights are
  // compared element by element: Adam divides by sqrt(v), so an element whose gradient is
  // near zero can move by up to lr either way on a rounding difference; nearly all elements
  // must agree to 1e-6 and none may differ by more than lr per step. (Measured on this
  // setup: the moments agree to < 1e-4 of their largest value after 2 steps; the
  // differences then grow about 30x per step, 6e-4 after 3 and 1e-2 after 4, which is
  // Adam amplifying rounding, not a different computation: steps 1 and 2 agree.)
  const auto wa = Tensors(one + "/last.ckpt"), wb = Tensors(two + "/last.ckpt");
  ASSERT_EQ(wa.size(), wb.size());
  int moments = 0;
  int64_t elements = 0, off = 0;
  double worst_moment = 0, worst_weight = 0;
  for (const auto& [name, ta] : wa) {
    if (name == "train.rng_state") continue;
    ASSERT_TRUE(wb.count(name)) << name;
    const auto a64 = ta.to(torch::kDouble), b64 = wb.at(name).to(torch::kDouble);
    ASSERT_EQ(a64.sizes(), b64.sizes()) << name;
    const auto diff = (a64 - b64).abs();
    if (name.find("exp_avg") != std::string::npos) {
      const double scale = a64.abs().max().item<double>();
      if (scale > 0) worst_moment = std::max(worst_moment, diff.max().item<double>() / scale);
      ++moments;
    } else if (name.rfind("depth.", 0) == 0 && ta.is_floating_point()) {
      elements += diff.numel();
      off += (diff > 1e-6).sum().item<int64_t>();
      worst_weight = std::max(worst_weight, diff.max().item<double>());
    }
  }
  EXPECT_EQ(moments, 176);  // exp_avg and exp_avg_sq of the depth network's 88 parameters
  EXPECT_LT(worst_moment, 1e-3) << "Adam moments: largest difference relative to the tensor's largest value";
  EXPECT_GT(elements, 1000000);
  EXPECT_LT(static_cast<double>(off) / elements, 1e-3) << off << " of " << elements << " weights differ by more than 1e-6";
  EXPECT_LE(worst_weight, 2 * 1e-4) << "no weight may differ by more than lr per step";
  // The weights moved between steps 1 and 2: the comparison is not of two copies of one state.
  auto start = testing::Exec(Bin("scat-train") + Args(*dir_ / "zero", 1));
  ASSERT_EQ(start.code, 0) << start.output;
  const auto w1 = Tensors(*dir_ / "zero" + std::string("/last.ckpt"));
  double moved = 0;
  for (const auto& [name, t] : w1)
    if (name.rfind("depth.", 0) == 0 && t.is_floating_point()) moved += (t - wa.at(name)).abs().sum().item<double>();
  EXPECT_GT(moved, 1e-3) << "step 2 changed the weights";
}

TEST_F(DistributedTrainTest, AResumedTwoRankRunEqualsAnUninterruptedOne) {
  const std::string full = *dir_ / "full", part = *dir_ / "part";
  auto a = testing::Exec(Bin("scat-train") + " --nproc 2" + Args(full, 6));
  ASSERT_EQ(a.code, 0) << a.output;
  auto b = testing::Exec(Bin("scat-train") + " --nproc 2" + Args(part, 3));
  ASSERT_EQ(b.code, 0) << b.output;
  auto c = testing::Exec(Bin("scat-train") + " --nproc 2 --resume --output " + part + " --set train.max_steps=6");
  ASSERT_EQ(c.code, 0) << c.output;
  const auto wa = Tensors(full + "/last.ckpt"), wc = Tensors(part + "/last.ckpt");
  ASSERT_EQ(wa.size(), wc.size());
  for (const auto& [name, t] : wa) {
    if (name == "train.rng_state") continue;
    EXPECT_TRUE(torch::equal(t, wc.at(name))) << name;
  }
}

// SCAT under two ranks: the generator, the history buffer (pushed every step, drawn over the
// global batch) and the gradient surgery on gradients averaged over the ranks; the ranks'
// weights are compared after every step (dist.check_every_steps=1) and the run fails if
// they differ. Rank 0 alone writes the cosine histogram.
TEST_F(DistributedTrainTest, ScatModeKeepsTheRanksIdentical) {
  const std::string out = *dir_ / "scat";
  auto r = testing::Exec(Bin("scat-train") + " --nproc 2 --data " + (*dir_ / "data") + " --output " + out +
                         " --set data.train_split=" + (*dir_ / "train.txt") +
                         " --set train.mode=scat --set model.width=64 --set model.height=64 --set train.batch_size=4"
                         " --set train.max_steps=4 --set train.threads=1 --set train.num_workers=1 --set data.val_split=none"
                         " --set output.plot=false --set output.log_every_steps=1 --set scat.buffer_push_every_steps=1"
                         " --set dist.check_every_steps=1 --set dist.timeout_seconds=60");
  ASSERT_EQ(r.code, 0) << r.output;
  auto hist = ReadFile(out + "/grad_cos.json");
  ASSERT_TRUE(hist.ok()) << hist.status();
  const auto j = nlohmann::json::parse(*hist);
  EXPECT_EQ(j["total"].get<int>(), 4) << "one cosine per step, not one per rank";
  EXPECT_EQ(r.output.find("weights differ"), std::string::npos) << r.output;
}

TEST_F(DistributedTrainTest, AKilledRankStopsTheOtherWithAClearError) {
  const int port = testing::FreeLoopbackPort();
  const std::string out = *dir_ / "killed";
  auto spawn = [&](int rank) {
    const std::string cmd = "RANK=" + std::to_string(rank) + " WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=" +
                            std::to_string(port) + " exec " + Bin("scat-train") + Args(out, 100000) + " > " +
                            (*dir_ / ("killed_" + std::to_string(rank) + ".log")) + " 2>&1";
    pid_t pid = fork();
    if (pid == 0) {
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    return pid;
  };
  const pid_t r0 = spawn(0), r1 = spawn(1);
  // Wait until the two ranks have taken steps together (rank 0 logs each step).
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool stepping = false;
  while (!stepping && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::ifstream log(out + "/log.jsonl");
    std::string line;
    int lines = 0;
    while (std::getline(log, line)) ++lines;
    stepping = lines >= 2;
  }
  ASSERT_TRUE(stepping) << "the ranks did not start training";
  kill(r1, SIGKILL);
  int s1 = 0;
  waitpid(r1, &s1, 0);
  // Rank 0 must end on its own, well before dist.timeout_seconds (60 s) would matter.
  const auto killed_at = std::chrono::steady_clock::now();
  int s0 = 0;
  pid_t done = 0;
  while ((done = waitpid(r0, &s0, WNOHANG)) == 0 && std::chrono::steady_clock::now() - killed_at < std::chrono::seconds(90))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (done == 0) {
    kill(r0, SIGKILL);
    waitpid(r0, &s0, 0);
    FAIL() << "rank 0 hung after its peer died";
  }
  ASSERT_TRUE(WIFEXITED(s0));
  EXPECT_EQ(WEXITSTATUS(s0), 1);
  std::ifstream log(*dir_ / "killed_0.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("UNAVAILABLE"), std::string::npos) << text;
  EXPECT_NE(text.find("(a peer stopped or timed out)"), std::string::npos) << text;
}

}  // namespace
}  // namespace scat::train
