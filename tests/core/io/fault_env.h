// FaultEnv: an Env (core/io/env.h) over the real file system that fails one chosen operation,
// for tests of "a failed write damages nothing". Every operation that changes the disk is a
// numbered write point: NewWritableFile, each Append, Sync, Close, RenameFile. Point
// `fail_at` (0-based) fails the way `mode` says; all others pass through.
#pragma once

#include <cerrno>
#include <memory>
#include <string>

#include "core/io/env.h"

namespace scat::testing {

class FaultEnv : public EnvWrapper {
 public:
  enum class Mode {
    kIoError,    // EIO: INTERNAL, nothing written at that point
    kDiskFull,   // ENOSPC before anything is written: RESOURCE_EXHAUSTED
    kShortWrite, // an Append writes half its bytes, then ENOSPC (other points: as kDiskFull)
  };
  FaultEnv(int fail_at, Mode mode) : EnvWrapper(Env::Default()), fail_at_(fail_at), mode_(mode) {}

  int points() const { return points_; }   // write points seen so far
  bool failed() const { return failed_; }  // whether the chosen point was reached

  StatusOr<std::unique_ptr<WritableFile>> NewWritableFile(const std::string& path) override {
    if (Fail()) return Error("cannot create", path);
    ASSIGN_OR_RETURN(auto file, target()->NewWritableFile(path));
    return std::unique_ptr<WritableFile>(new File(this, path, std::move(file)));
  }
  Status RenameFile(const std::string& from, const std::string& to) override {
    if (Fail()) return Error("rename failed onto", to);
    return target()->RenameFile(from, to);
  }

 private:
  class File : public WritableFile {
   public:
    File(FaultEnv* env, std::string path, std::unique_ptr<WritableFile> base)
        : env_(env), path_(std::move(path)), base_(std::move(base)) {}
    Status Append(std::string_view bytes) override {
      if (env_->Fail()) {
        if (env_->mode_ == Mode::kShortWrite) RETURN_IF_ERROR(base_->Append(bytes.substr(0, bytes.size() / 2)));
        return env_->Error("write failed for", path_);
      }
      return base_->Append(bytes);
    }
    Status Sync() override { return env_->Fail() ? env_->Error("fsync failed for", path_) : base_->Sync(); }
    Status Close() override {
      if (closed_) return Status::Ok();
      closed_ = true;
      Status real = base_->Close();  // the descriptor is released either way
      if (env_->Fail()) return env_->Error("close failed for", path_);
      return real;
    }

   private:
    FaultEnv* env_;
    std::string path_;
    std::unique_ptr<WritableFile> base_;
    bool closed_ = false;
  };

  bool Fail() {
    const bool hit = points_++ == fail_at_;
    failed_ = failed_ || hit;
    return hit;
  }
  Status Error(const std::string& what, const std::string& path) const {
    return ErrnoStatus(what, path, mode_ == Mode::kIoError ? EIO : ENOSPC);
  }

  int fail_at_;
  Mode mode_;
  int points_ = 0;
  bool failed_ = false;
};

}  // namespace scat::testing
