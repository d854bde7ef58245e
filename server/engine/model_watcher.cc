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

ModelFileWatch::ModelFileWatch(ModelManager* models, Env* env) : models_(models), env_(env) {
  // The served file's signature now, before the watcher's thread starts: a replacement made
  // right after the server is ready is a change to reload, not the baseline (taken at the first
  // poll, one interval later, it hid such a replacement: WatchTest failed that way under load).
  auto current = models_->Current();
  path_ = current ? current->path : std::string();
  known_ = current ? SignatureOf(path_, env_) : FileSignature{};
}

bool ModelFileWatch::Poll() {
  auto current = models_->Current();
  if (!current) return false;
  if (current->path != path_) {  // no model at the start, or another file was loaded (admin reload)
    path_ = current->path;
    known_ = SignatureOf(path_, env_);
    has_pending_ = false;
    return false;
  }
  const FileSignature sig = SignatureOf(path_, env_);
  if (sig == known_ || sig.mtime_ns < 0) {
    has_pending_ = false;  // unchanged, or missing for now (being replaced): wait
    return false;
  }
  if (!has_pending_ || pending_ != sig) {
    pending_ = sig;  // changed: reload once it holds still for one more poll
    has_pending_ = true;
    return false;
  }
  has_pending_ = false;
  known_ = sig;  // tried once per change, whatever the outcome
  ++attempts_;
  spdlog::info("event=model_file_changed path={} size={}", path_, sig.size);
  auto r = models_->Reload("");
  if (r.ok()) {
    spdlog::info("event=watch_reload result=ok model={} version={} previous_version={}", r->current.model_id,
                 r->current.version, r->previous.version);
    if (auto now = models_->Current()) path_ = now->path;
  } else {
    spdlog::warn("event=watch_reload result=refused path={} code={} message=\"{}\"", path_,
                 StatusCodeName(r.status().code()), r.status().message());
  }
  return true;
}

ModelWatcher::ModelWatcher(ModelManager* models, double interval_seconds, Env* env)
    : watch_(models, env), interval_seconds_(interval_seconds), env_(env) {
  thread_ = std::thread([this] { Loop(); });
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

void ModelWatcher::Loop() {
  const auto interval =
      std::chrono::duration_cast<Env::Clock::duration>(std::chrono::duration<double>(interval_seconds_));
  std::unique_lock<std::mutex> lock(mu_);
  while (!env_->WaitUntil(cv_, lock, env_->Now() + interval, [&] { return stop_; })) {
    lock.unlock();
    const bool attempted = watch_.Poll();
    lock.lock();
    if (attempted) ++attempts_;
  }
}

}  // namespace scat::serve
