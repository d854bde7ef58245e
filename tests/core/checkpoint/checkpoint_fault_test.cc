// A checkpoint save that fails at any write point (create, each 1 MiB write, fsync, close,
// rename), by an I/O error, a full disk or a short write, returns that error and leaves the
// previous checkpoint intact and readable, with no temporary file behind (FaultEnv); and a
// real full disk (the kernel refusing the write: RLIMIT_FSIZE) does the same.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <filesystem>

#include "core/checkpoint/checkpoint.h"
#include "core/io/file.h"
#include "tests/core/io/fault_env.h"
#include "tests/test_util.h"

namespace scat {
namespace {
namespace fs = std::filesystem;
using testing::FaultEnv;

// About 3.6 MB of tensors: four 1 MiB chunks when written.
Checkpoint Sized(float fill) {
  Checkpoint c;
  c.metadata.training_mode = "baseline";
  c.tensors.emplace_back("depth.a", torch::full({600000}, fill));
  c.tensors.emplace_back("depth.b", torch::full({300000}, fill + 1));
  return c;
}

void ExpectHolds(const std::string& path, float fill) {
  auto c = ReadCheckpoint(path);
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->tensors.size(), 2u);
  EXPECT_TRUE(torch::equal(c->tensors[0].second, torch::full({600000}, fill)));
  EXPECT_TRUE(torch::equal(c->tensors[1].second, torch::full({300000}, fill + 1)));
}

int FilesIn(const std::string& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

TEST(CheckpointFaultTest, AFailedSaveAtEveryWritePointLeavesThePreviousCheckpoint) {
  testing::TempDir dir;
  const std::string path = dir / "last.ckpt";
  ASSERT_TRUE(WriteCheckpoint(path, Sized(1)).ok());
  // Count the write points of one save.
  FaultEnv counter(-1, FaultEnv::Mode::kIoError);
  ASSERT_TRUE(WriteCheckpoint(dir / "probe.ckpt", Sized(5), &counter).ok());
  fs::remove(dir / "probe.ckpt");
  const int points = counter.points();
  EXPECT_GE(points, 8);  // create, 4 writes, fsync, close, rename
  int failures = 0;
  for (auto mode : {FaultEnv::Mode::kIoError, FaultEnv::Mode::kDiskFull, FaultEnv::Mode::kShortWrite}) {
    for (int k = 0; k < points; ++k) {
      FaultEnv env(k, mode);
      const Status s = WriteCheckpoint(path, Sized(2), &env);
      ASSERT_TRUE(env.failed());
      ASSERT_FALSE(s.ok()) << "point " << k;
      EXPECT_EQ(s.code(), mode == FaultEnv::Mode::kIoError ? StatusCode::kInternal : StatusCode::kResourceExhausted)
          << s;
      EXPECT_NE(s.message().find(dir.path()), std::string::npos) << s;  // names the file
      ExpectHolds(path, 1);
      EXPECT_EQ(FilesIn(dir.path()), 1) << "a temporary file was left behind at point " << k;
      ++failures;
    }
  }
  EXPECT_EQ(failures, 3 * points);
  // Without a fault the new checkpoint replaces the old one.
  ASSERT_TRUE(WriteCheckpoint(path, Sized(2)).ok());
  ExpectHolds(path, 2);
}

TEST(CheckpointFaultTest, ARealFullDiskLeavesThePreviousCheckpoint) {
  testing::TempDir dir;
  const std::string path = dir / "last.ckpt";
  ASSERT_TRUE(WriteCheckpoint(path, Sized(1)).ok());
  const pid_t pid = fork();
  if (pid == 0) {
    // The kernel refuses writes past 1 MiB per file (EFBIG, as a full disk does with ENOSPC).
    signal(SIGXFSZ, SIG_IGN);
    rlimit limit{1 << 20, 1 << 20};
    setrlimit(RLIMIT_FSIZE, &limit);
    const Status s = WriteCheckpoint(path, Sized(2));
    _exit(s.code() == StatusCode::kResourceExhausted ? 42 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 42) << "the save did not fail with RESOURCE_EXHAUSTED";
  ExpectHolds(path, 1);
  EXPECT_EQ(FilesIn(dir.path()), 1);
}

}  // namespace
}  // namespace scat
