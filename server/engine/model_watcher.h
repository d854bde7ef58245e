// ModelWatcher: hot reload when the served checkpoint file changes on disk.
//
// Every interval it reads the signature (modification time, size, inode) of the file the
// current model was loaded from. A new signature that is the same on the next poll (so a
// file still being copied is not read half-written) triggers ModelManager::Reload("") — the
// same confined, validated reload as the admin ReloadModel RPC: a bad file is refused, the
// old model keeps serving, and that signature is not tried again until the file changes.
//
// ModelFileWatch is one poll's decision with no thread and no clock (tests drive it poll by
// poll, without sleeping); ModelWatcher calls it every interval on its own thread.
//
// Thread-safety: ModelFileWatch is used by one thread at a time. ModelWatcher owns one polling
// thread; Stop() may be called from any thread. The model manager (and the Env) must outlive
// both.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "core/io/env.h"
#include "server/engine/model_manager.h"

namespace scat::serve {

struct FileSignature {
  int64_t mtime_ns = -1;
  int64_t size = -1;
  uint64_t inode = 0;
  bool operator==(const FileSignature& o) const {
    return mtime_ns == o.mtime_ns && size == o.size && inode == o.inode;
  }
  bool operator!=(const FileSignature& o) const { return !(*this == o); }
};

// The file's signature; mtime_ns = -1 when it cannot be read (missing).
FileSignature SignatureOf(const std::string& path, Env* env = Env::Default());

class ModelFileWatch {
 public:
  // Takes the served file's signature now: a change after this is a change to reload.
  explicit ModelFileWatch(ModelManager* models, Env* env = Env::Default());
  // One poll: reads the served file's signature and, when a new one has held for two polls,
  // reloads. Returns whether it attempted a reload (successful or refused).
  bool Poll();
  int attempts() const { return attempts_; }

 private:
  ModelManager* const models_;
  Env* const env_;
  std::string path_;     // the file the serving model came from
  FileSignature known_;  // its signature when the watch began or a change was last tried
  // A new signature seen once, waiting to settle (a flag, not std::optional: GCC 12 -O3
  // warns about std::optional<FileSignature> here).
  bool has_pending_ = false;
  FileSignature pending_;
  int attempts_ = 0;
};

class ModelWatcher {
 public:
  // Polls every `interval_seconds` (> 0) of `env`'s clock until Stop(); `env` also serves
  // the polls' stat calls.
  ModelWatcher(ModelManager* models, double interval_seconds, Env* env = Env::Default());
  ~ModelWatcher();  // Stop()s
  void Stop();

  // Reloads attempted so far (successful or refused).
  int attempts() const;

 private:
  void Loop();

  ModelFileWatch watch_;  // used by the polling thread only
  const double interval_seconds_;
  Env* const env_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;  // guarded by mu_
  int attempts_ = 0;   // guarded by mu_
  std::thread thread_;
};

}  // namespace scat::serve
