// A recording EngineMetrics for engine tests: every call kept, in order, read back as a copy.
// Thread-safe (the batcher reports from its workers).
#pragma once

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "server/engine/engine_metrics.h"

namespace scat::serve::testing {

class RecordingMetrics : public EngineMetrics {
 public:
  struct Record {
    std::vector<double> queue_waits;
    std::vector<int> batch_sizes;
    std::map<std::string, int> queue_depth;      // the last value per priority
    std::map<std::string, int> max_queue_depth;  // the largest value per priority
    std::vector<std::string> serving;            // model ids, in order
    std::vector<bool> reloads;
  };

  void QueueWait(double seconds) override {
    std::lock_guard<std::mutex> lock(mu_);
    r_.queue_waits.push_back(seconds);
  }
  void BatchRan(int batch_size, double /*seconds*/) override {
    std::lock_guard<std::mutex> lock(mu_);
    r_.batch_sizes.push_back(batch_size);
  }
  void SetQueueDepth(const std::string& priority, int depth) override {
    std::lock_guard<std::mutex> lock(mu_);
    r_.queue_depth[priority] = depth;
    int& m = r_.max_queue_depth[priority];
    if (depth > m) m = depth;
  }
  void ModelServing(const ModelIdentity& id, double /*load_seconds*/) override {
    std::lock_guard<std::mutex> lock(mu_);
    r_.serving.push_back(id.model_id);
  }
  void ReloadDone(bool ok) override {
    std::lock_guard<std::mutex> lock(mu_);
    r_.reloads.push_back(ok);
  }
  Record Get() const {
    std::lock_guard<std::mutex> lock(mu_);
    return r_;
  }

 private:
  mutable std::mutex mu_;
  Record r_;
};

}  // namespace scat::serve::testing
