// ModelWatcher: hot reload when the served checkpoint file changes on disk.
//
// Every interval it reads the signature (modification time, size, inode) of the file the
// current model was loaded from. A new signature that is the same on the next poll (so a
// file still being copied is not read half-written) triggers ModelManager::Reload("") — the
// same confined, validated reload as the admin ReloadModel RPC: a bad file is refused, the
// old model keeps serving, and that signature is not tried again until the file changes.
//
// Thread-safety: owns one polling thread; Stop() may be called from any thread. The model
// manager must outlive the watcher.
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

class ModelWatcher {
 public:
  // Polls every `interval_seconds` (> 0) until Stop().
  ModelWatcher(ModelManager* models, double interval_seconds);
  ~ModelWatcher();  // Stop()s
  void Stop();

  // Reloads attempted so far (successful or refused).
  int attempts() const;

 private:
  void Loop(std::string path, FileSignature known);

  ModelManager* const models_;
  const double interval_seconds_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;  // guarded by mu_
  int attempts_ = 0;   // guarded by mu_
  std::thread thread_;
};

}  // namespace scat::serve
