#include "server/engine/model_watcher.h"

#include <spdlog/spdlog.h>

#include <chrono>

namespace scat::serve {

FileSignature SignatureOf(const std::string& path, Env* env) {
  FileSignature sig;
  auto st = env->Stat(path);
  if (!st.ok()) return sig;
  sig.mtime_ns = st->mtime_ns;
  sig.size = st->size;
  sig.inode = st->inode;
  return sig;
}

ModelWatcher::ModelWatcher(ModelManager* models, double interval_seconds)
    : models_(models), interval_seconds_(interval_seconds) {
  // The served file's signature now, before the constructor returns: a replacement made right
  // after the server is ready is a change to reload, not the baseline (taken at the first
  // poll, one interval later, it hid such a replacement: WatchTest failed that way under load).
  auto current = models_->Current();
  std::string path = current ? current->path : std::string();
  const FileSignature known = current ? SignatureOf(path) : FileSignature{};
  thread_ = std::thread([this, path, known] { Loop(path, known); });
}

ModelWatcher::~ModelWatcher() { Stop(); }

void ModelWatcher::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

int ModelWatcher::attempts() const {
  std::lock_guard<std::mutex> lock(mu_);
  return attempts_;
}

void ModelWatcher::Loop(std::string path, FileSignature known) {
  const auto interval = std::chrono::duration<double>(interval_seconds_);
  // path: the file the serving model came from; known: its signature when the watch began or
  // a change was last tried.
  // A new signature seen once, waiting to settle (a flag, not std::optional: GCC 12 -O3
  // warns about std::optional<FileSignature> here).
  bool has_pending = false;
  FileSignature pending;
  std::unique_lock<std::mutex> lock(mu_);
  while (!cv_.wait_for(lock, interval, [&] { return stop_; })) {
    lock.unlock();
    auto current = models_->Current();
    if (current) {
      if (current->path != path) {  // no model at the start, or another file was loaded (admin reload)
        path = current->path;
        known = SignatureOf(path);
        has_pending = false;
      } else {
        const FileSignature sig = SignatureOf(path);
        if (sig == known || sig.mtime_ns < 0) {
          has_pending = false;  // unchanged, or missing for now (being replaced): wait
        } else if (!has_pending || pending != sig) {
          pending = sig;  // changed: reload once it holds still for one more poll
          has_pending = true;
        } else {
          has_pending = false;
          known = sig;  // tried once per change, whatever the outcome
          spdlog::info("event=model_file_changed path={} size={}", path, sig.size);
          {
            std::lock_guard<std::mutex> l(mu_);
            ++attempts_;
          }
          auto r = models_->Reload("");
          if (r.ok()) {
            spdlog::info("event=watch_reload result=ok model={} version={} previous_version={}", r->current.model_id,
                         r->current.version, r->previous.version);
            path = models_->Current() ? models_->Current()->path : path;
          } else {
            spdlog::warn("event=watch_reload result=refused path={} code={} message=\"{}\"", path,
                         StatusCodeName(r.status().code()), r.status().message());
          }
        }
      }
    }
    lock.lock();
  }
}

}  // namespace scat::serve
