// EngineMetrics: what the engine (batcher, model manager) reports while it runs, as plain
// values. The engine owns this interface and never sees how it is exported: the server
// implements it with MetricsReporter (Prometheus, server/metrics/), tests with a recording
// fake (tests/server/engine/recording_metrics.h). So the engine does not depend on the
// metrics code; the metrics code depends on the engine's types only through this header.
//
// Thread-safety: implementations must accept calls from any thread (the batcher's workers,
// the reload path).
#pragma once

#include <string>

#include "server/engine/loaded_model.h"

namespace scat::serve {

class EngineMetrics {
 public:
  virtual ~EngineMetrics() = default;
  // One frame's wait from enqueue to the start of its batch.
  virtual void QueueWait(double seconds) = 0;
  // One forward pass over `batch_size` frames.
  virtual void BatchRan(int batch_size, double seconds) = 0;
  // Frames waiting in the batcher, by priority ("live", "background" or "probe").
  virtual void SetQueueDepth(const std::string& priority, int depth) = 0;
  // A model started serving (initial load or reload).
  virtual void ModelServing(const ModelIdentity& id, double load_seconds) = 0;
  // A reload attempt: ok, or refused (the old model keeps serving).
  virtual void ReloadDone(bool ok) = 0;
};

}  // namespace scat::serve
