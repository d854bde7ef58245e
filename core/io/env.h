// Env: the operating-system calls that file writing, file watching and waiting on time go
// through (LevelDB's idea), so that a test can make them fail or move the clock.
// Env::Default() is the real file system and steady clock; tests wrap it
// (tests/core/io/fault_env.h) to fail the Nth write, write short, fail fsync, fill the disk
// or fail the rename, and check that nothing already written is damaged.
//
// Who uses it: WriteFileAtomic (core/io/file.h) and through it every checkpoint, config and
// result the project writes; ReadFile, and through it ReadCheckpoint, LoadModel and
// DepthEstimator::Create (DepthEstimatorOptions.env: the server's model loads); the server's
// model watcher (Stat, and its polling interval through WaitUntil); the batcher
// (server/engine/batcher.h): frame deadlines, the batching delay and the probe's quiet time
// read Now() and wait with WaitUntil, so a test clock (tests/core/io/manual_clock_env.h)
// decides them without sleeping.
//
// Thread-safety: Env::Default() is safe from any thread; a WritableFile belongs to one.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "core/util/status.h"

namespace scat {

// A file being written, created empty. Errors carry the path; ENOSPC is RESOURCE_EXHAUSTED.
class WritableFile {
 public:
  virtual ~WritableFile() = default;
  virtual Status Append(std::string_view bytes) = 0;  // all of `bytes`, or an error
  virtual Status Sync() = 0;                          // the bytes are on the device
  virtual Status Close() = 0;                         // idempotent; the destructor closes
};

struct FileStat {
  int64_t size = 0;
  int64_t mtime_ns = 0;
  uint64_t inode = 0;
};

class Env {
 public:
  virtual ~Env() = default;
  // The process's real file system (never deleted).
  static Env* Default();

  virtual StatusOr<std::unique_ptr<WritableFile>> NewWritableFile(const std::string& path) = 0;
  virtual StatusOr<std::string> ReadFile(const std::string& path) = 0;
  virtual Status RenameFile(const std::string& from, const std::string& to) = 0;
  virtual Status RemoveFile(const std::string& path) = 0;
  // fsync of a directory (makes a rename in it durable).
  virtual Status SyncDir(const std::string& dir) = 0;
  // NOT_FOUND when missing.
  virtual StatusOr<FileStat> Stat(const std::string& path) = 0;
  virtual Status MakeDirs(const std::string& path) = 0;

  // The monotonic clock every deadline and delay is measured on. Default: steady_clock.
  using Clock = std::chrono::steady_clock;
  virtual Clock::time_point Now();
  // Blocks on `cv` (with `lock` held, as condition_variable::wait_until) until `done()` is
  // true or Now() has reached `until`, and returns done(). Whoever makes done() true
  // notifies `cv`. Default: cv.wait_until on the steady clock.
  virtual bool WaitUntil(std::condition_variable& cv, std::unique_lock<std::mutex>& lock,
                         Clock::time_point until, const std::function<bool()>& done);
};

// An Env that passes every call to another (LevelDB's EnvWrapper): a test Env derives from it
// and overrides only what it changes. `target` must outlive it.
class EnvWrapper : public Env {
 public:
  explicit EnvWrapper(Env* target) : target_(target) {}
  Env* target() const { return target_; }

  StatusOr<std::unique_ptr<WritableFile>> NewWritableFile(const std::string& path) override {
    return target_->NewWritableFile(path);
  }
  StatusOr<std::string> ReadFile(const std::string& path) override { return target_->ReadFile(path); }
  Status RenameFile(const std::string& from, const std::string& to) override { return target_->RenameFile(from, to); }
  Status RemoveFile(const std::string& path) override { return target_->RemoveFile(path); }
  Status SyncDir(const std::string& dir) override { return target_->SyncDir(dir); }
  StatusOr<FileStat> Stat(const std::string& path) override { return target_->Stat(path); }
  Status MakeDirs(const std::string& path) override { return target_->MakeDirs(path); }
  Clock::time_point Now() override { return target_->Now(); }
  bool WaitUntil(std::condition_variable& cv, std::unique_lock<std::mutex>& lock, Clock::time_point until,
                 const std::function<bool()>& done) override {
    return target_->WaitUntil(cv, lock, until, done);
  }

 private:
  Env* const target_;
};

// Status for an errno of an operation on a path: ENOENT → NOT_FOUND, EACCES/EPERM/EROFS →
// PERMISSION_DENIED, ENOSPC/EDQUOT/EFBIG → RESOURCE_EXHAUSTED, others INTERNAL.
Status ErrnoStatus(const std::string& what, const std::string& path, int err);

}  // namespace scat
