// Ten SIGKILLs of a real scat-train run (issue "Hardening": kill -9 at 10 random moments, inside
// a checkpoint write too), each resumed and compared with the uninterrupted run. About 3-4
// minutes on 2 cores (eleven runs that save a 330 MB checkpoint every step; 131 s quiet), hence `slow`:
//   SCAT_TEST_LABELS=slow scripts/test.sh   or   build/bin/test_trainer_slow --gtest_filter='ResumeTest.*'
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <random>

#include "core/io/file.h"
#include "tests/trainer/resume_fixture.h"

namespace scat::train {
namespace {
namespace fs = std::filesystem;

// Ten SIGKILLs at random moments of a run that saves every step, two of them timed to land
// inside a checkpoint write (the moment its temporary file appears): every resume ends with
// exactly the uninterrupted run's weights, optimiser state and position, and the killed
// writer's temporary file is removed, never loaded.
TEST_F(ResumeTest, TenKillsAtRandomMomentsEachResumeExactly) {
  const std::string ref = *dir_ / "kill_ref";
  const std::string every = " --set train.max_steps=8 --set output.checkpoint_every_steps=1";
  const auto t0 = std::chrono::steady_clock::now();
  auto full = testing::Exec(Bin("scat-train") + Args(ref) + every);
  ASSERT_EQ(full.code, 0) << full.output;
  const double run_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::mt19937 rng(2026);
  int in_write = 0, resumed = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const std::string out = *dir_ / ("kill_" + std::to_string(trial));
    pid_t pid = Spawn(Args(out) + every);
    bool saw_temp = false;
    if (trial < 2) {  // at a checkpoint write: as soon as a temporary checkpoint file exists
      ASSERT_TRUE(WaitForFile(out + "/last.ckpt", 300));
      const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(300);
      while (!saw_temp && std::chrono::steady_clock::now() < end) {
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(out, ec)) {
          if (e.path().filename().string().rfind("last.ckpt.tmp.", 0) == 0) saw_temp = true;
        }
        if (!saw_temp) std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
    } else {  // anywhere after the first checkpoint
      ASSERT_TRUE(WaitForFile(out + "/last.ckpt", 300));
      std::uniform_real_distribution<double> when(0.0, 0.8 * run_seconds);
      std::this_thread::sleep_for(std::chrono::duration<double>(when(rng)));
    }
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFSIGNALED(status)) {  // it finished first: nothing to resume
      EXPECT_EQ(WEXITSTATUS(status), 0);
      ExpectSameState(ref + "/last.ckpt", out + "/last.ckpt");
      continue;
    }
    bool temp_left = false;
    for (const auto& e : fs::directory_iterator(out)) {
      temp_left = temp_left || e.path().filename().string().find(".tmp.") != std::string::npos;
    }
    in_write += temp_left ? 1 : 0;
    const int64_t at = StepOf(out + "/last.ckpt");
    EXPECT_GE(at, 1) << "trial " << trial;
    auto again = testing::Exec(Bin("scat-train") + " --resume --output " + out);
    ASSERT_EQ(again.code, 0) << again.output;
    ++resumed;
    ExpectSameState(ref + "/last.ckpt", out + "/last.ckpt");
    for (const auto& e : fs::directory_iterator(out)) {
      EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path() << " left after the resume";
    }
    if (temp_left) {
      EXPECT_NE(again.output.find("left by an interrupted write"), std::string::npos) << again.output;
    }
  }
  std::printf("10 kills: %d resumed (%d inside a checkpoint write), %d after the run had finished\n", resumed, in_write,
              10 - resumed);
  EXPECT_GE(in_write, 2);  // the two timed kills
  EXPECT_GE(resumed, 6);
}

}  // namespace
}  // namespace scat::train
