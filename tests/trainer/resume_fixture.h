// ResumeTest: real scat-train processes on the tiny TinyCity set (tiny_training_set.h), one
// thread each, started, killed and resumed; the final checkpoints compared tensor by tensor.
// Shared by tests/trainer/train/resume_test.cc and tests/trainer/slow/kill_resume_test.cc.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "core/checkpoint/checkpoint.h"
#include "tests/test_util.h"
#include "tests/trainer/tiny_training_set.h"

namespace scat::train {

inline std::string Bin(const std::string& name) { return testing::BinDir() + "/" + name; }

class ResumeTest : public testing::TinyTrainingSetTest {
 protected:

  // 12 samples, batch 2: 6 steps per epoch, so 10 steps cross an epoch boundary.
  static std::string Args(const std::string& out) {
    return " --data " + (*dir_ / "data") + " --output " + out +
           " --set data.train_split=" + (*dir_ / "train.txt") +
           " --set model.width=64 --set model.height=64 --set train.batch_size=2 --set train.epochs=5"
           " --set train.max_steps=10 --set output.checkpoint_every_steps=4 --set train.threads=1"
           " --set train.num_workers=1 --set data.val_split=none --set output.plot=false --set output.log_every_steps=1";
  }

  // Starts scat-train in the background; returns its pid.
  static pid_t Spawn(const std::string& args) {
    const std::string cmd = "exec " + Bin("scat-train") + args + " >/dev/null 2>&1";
    pid_t pid = fork();
    if (pid == 0) {
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    return pid;
  }

  static bool WaitForFile(const std::string& path, double seconds) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (std::filesystem::exists(path)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  static int64_t StepOf(const std::string& ckpt) {
    auto meta = ReadCheckpointMetadata(ckpt);
    return meta.ok() ? meta->hyperparameters["resume"]["global_step"].get<int64_t>() : -1;
  }

  static void ExpectSameState(const std::string& a_path, const std::string& b_path) {
    auto a = ReadCheckpoint(a_path);
    auto b = ReadCheckpoint(b_path);
    ASSERT_TRUE(a.ok()) << a.status();
    ASSERT_TRUE(b.ok()) << b.status();
    ASSERT_EQ(a->tensors.size(), b->tensors.size());
    int compared = 0;
    for (size_t i = 0; i < a->tensors.size(); ++i) {
      ASSERT_EQ(a->tensors[i].first, b->tensors[i].first);
      if (a->tensors[i].first == "train.rng_state") continue;  // also restored, not compared
      EXPECT_TRUE(torch::equal(a->tensors[i].second, b->tensors[i].second)) << a->tensors[i].first;
      ++compared;
    }
    EXPECT_GT(compared, 400);  // depth, pose and Adam moments
    EXPECT_EQ(a->metadata.hyperparameters["resume"], b->metadata.hyperparameters["resume"]);
  }
};

}  // namespace scat::train
