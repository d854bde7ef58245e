// A run killed with SIGKILL (or stopped with SIGINT) and resumed ends with exactly the weights
// and optimiser state of an uninterrupted run. Real scat-train processes on a tiny TinyCity
// set, one thread each.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "core/checkpoint/checkpoint.h"
#include "core/io/file.h"
#include "tests/test_util.h"
#include "tests/trainer/resume_fixture.h"
#include "trainer/train/progress.h"

namespace scat::train {
namespace {
namespace fs = std::filesystem;

TEST_F(ResumeTest, KilledAndResumedEqualsUninterrupted) {
  const std::string a = *dir_ / "a", b = *dir_ / "b", c = *dir_ / "c";
  auto full = testing::Exec(Bin("scat-train") + Args(a));
  ASSERT_EQ(full.code, 0) << full.output;
  EXPECT_EQ(StepOf(a + "/last.ckpt"), 10);

  // SIGKILL as soon as the first periodic checkpoint (step 4) is there.
  pid_t pid = Spawn(Args(b));
  ASSERT_TRUE(WaitForFile(b + "/last.ckpt", 300)) << "no checkpoint appeared";
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it could be killed";
  const int64_t killed_at = StepOf(b + "/last.ckpt");
  EXPECT_GE(killed_at, 4);
  EXPECT_LT(killed_at, 10);
  auto resumed = testing::Exec(Bin("scat-train") + " --resume --output " + b);
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  ExpectSameState(a + "/last.ckpt", b + "/last.ckpt");
  // The log reads as one run: steps 1..10 once each.
  auto log = ReadJsonl(b + "/log.jsonl");
  ASSERT_TRUE(log.ok());
  std::vector<int64_t> steps;
  for (const auto& r : *log) {
    if (r.contains("loss")) steps.push_back(r["step"].get<int64_t>());
  }
  ASSERT_EQ(steps.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(steps[i], i + 1);

  // SIGINT: saves where it is and exits 130; resuming again ends in the same place.
  pid = Spawn(Args(c));
  ASSERT_TRUE(WaitForFile(c + "/log.jsonl", 300));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 130) {
    EXPECT_LT(StepOf(c + "/last.ckpt"), 10);
    auto again = testing::Exec(Bin("scat-train") + " --resume --output " + c);
    ASSERT_EQ(again.code, 0) << again.output;
  } else {
    EXPECT_EQ(WEXITSTATUS(status), 0);  // it had already finished
  }
  ExpectSameState(a + "/last.ckpt", c + "/last.ckpt");
}

TEST_F(ResumeTest, AFreshRunRefusesAnOccupiedFolderAndATruncatedCheckpointIsRefused) {
  const std::string d = *dir_ / "d";
  auto first = testing::Exec(Bin("scat-train") + Args(d) + " --set train.max_steps=1");
  ASSERT_EQ(first.code, 0) << first.output;
  auto again = testing::Exec(Bin("scat-train") + Args(d) + " --set train.max_steps=1");
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.output.find("already holds a run"), std::string::npos) << again.output;
  // Truncate last.ckpt: resuming says DATA_LOSS and leaves the file as it was.
  const auto size = fs::file_size(d + "/last.ckpt");
  fs::resize_file(d + "/last.ckpt", size / 2);
  auto broken = testing::Exec(Bin("scat-train") + " --resume --output " + d);
  EXPECT_EQ(broken.code, 2);
  EXPECT_NE(broken.output.find("DATA_LOSS"), std::string::npos) << broken.output;
  EXPECT_EQ(fs::file_size(d + "/last.ckpt"), size / 2);
}

// Stereo-only and supervised runs have no pose network: none is trained, saved or resumed,
// and freezing the depth network for it is refused.
TEST_F(ResumeTest, RunsWithoutTemporalSourcesHoldNoPoseNetwork) {
  auto pose_tensors = [](const std::string& path) {
    auto c = ReadCheckpoint(path);
    EXPECT_TRUE(c.ok()) << c.status();
    int n = 0, depth = 0;
    for (const auto& [name, t] : c->tensors) {
      n += name.rfind("pose.", 0) == 0;
      depth += name.rfind("depth.", 0) == 0;
    }
    EXPECT_GT(depth, 100) << path;
    EXPECT_EQ(c->metadata.has_pose, n > 0) << path;
    return n;
  };
  const std::string s = *dir_ / "stereo_only", sup = *dir_ / "supervised";
  auto stereo = testing::Exec(Bin("scat-train") + Args(s) + " --set data.frame_ids=0,s --set train.max_steps=2");
  ASSERT_EQ(stereo.code, 0) << stereo.output;
  EXPECT_EQ(pose_tensors(s + "/last.ckpt"), 0);
  auto resumed = testing::Exec(Bin("scat-train") + " --resume --output " + s + " --set train.max_steps=3");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_EQ(StepOf(s + "/last.ckpt"), 3);
  EXPECT_EQ(pose_tensors(s + "/last.ckpt"), 0);

  auto supervised = testing::Exec(Bin("scat-train") + Args(sup) + " --set train.mode=supervised --set train.max_steps=1");
  ASSERT_EQ(supervised.code, 0) << supervised.output;
  EXPECT_EQ(pose_tensors(sup + "/last.ckpt"), 0);
  // Fine-tuning from it with temporal frames starts a fresh pose network.
  auto fine = testing::Exec(Bin("scat-train") + Args(*dir_ / "fine") + " --set train.max_steps=1 --set model.init_checkpoint=" +
                            sup + "/last.ckpt");
  ASSERT_EQ(fine.code, 0) << fine.output;
  EXPECT_NE(fine.output.find("pose network fresh"), std::string::npos) << fine.output;
  EXPECT_GT(pose_tensors((*dir_ / "fine") + "/last.ckpt"), 50);

  auto frozen = testing::Exec(Bin("scat-train") + Args(*dir_ / "frozen") + " --set data.frame_ids=0,s --set train.freeze_depth_steps=5");
  EXPECT_EQ(frozen.code, 2) << frozen.output;
  EXPECT_NE(frozen.output.find("train.freeze_depth_steps trains only the pose network, and this run has none"), std::string::npos)
      << frozen.output;
}

}  // namespace
}  // namespace scat::train
