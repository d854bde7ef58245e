// Batcher: the dynamic batcher between request handlers and the network.
//
// Handlers preprocess their frame (DepthEstimator::Preprocess, in the handler's thread) and
// Submit() a BatchJob; inference threads take up to max_batch_size jobs of the same model,
// waiting at most max_queue_delay_us after the oldest one arrived for the batch to fill, run
// one DepthModel::Predict over the concatenated inputs, and fulfil each job's promise with
// its own disparity. Three priorities:
//  - live jobs (Estimate, EstimateStream) go first;
//  - background jobs (StressTest) fill what is left of a batch and run only when no live
//    job waits;
//  - probe jobs (the live robustness probe) run last and alone: one frame per forward pass,
//    only when no live or background job waits, no live batch runs, and either live traffic
//    is quiet (no live frame arrived or finished for max(probe_idle_us, 2 x the mean gap
//    between live arrivals)) or the pass fits in the gap before the next live frame is due
//    (now + 1.25 x the mean one-frame forward time <= last arrival + the mean gap, for
//    regular traffic such as a camera). A live frame that arrives during a probe forward
//    pass anyway waits for at most that one pass.
//
// Admission and expiry:
//  - a full queue rejects at once: RESOURCE_EXHAUSTED (Submit's return value);
//  - when a job is dequeued, an expired deadline completes it with DEADLINE_EXCEEDED and a
//    cancelled call with CANCELLED, without running it;
//  - after Stop(), Submit answers UNAVAILABLE and jobs still queued are completed with
//    UNAVAILABLE.
//
// Time: every deadline, the batching delay and the probe's quiet time are read from the
// Env's clock and waited for with Env::WaitUntil (the real steady clock by default; tests
// move a manual clock instead of sleeping).
//
// Thread-safety: Submit() and Stop() may be called from any thread. Ownership: jobs are
// shared between the submitter (who waits on `result`) and the batcher.
#pragma once

#include <torch/types.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "core/io/env.h"
#include "core/util/status.h"
#include "server/engine/loaded_model.h"

namespace scat::serve {

class EngineMetrics;

struct BatcherOptions {
  // Most frames per forward pass. Default: 8.
  int max_batch_size = 8;
  // How long the oldest queued frame may wait for a batch to fill, in µs; 0 runs whatever is
  // queued at once (Triton's default). Default: 0.
  int64_t max_queue_delay_us = 0;
  // Most live frames waiting; one more is refused with RESOURCE_EXHAUSTED. Default: 64.
  int max_queue_size = 64;
  // Most background (stress test) frames waiting; also the cap of probe frames waiting.
  // Default: 256.
  int max_background_queue_size = 256;
  // Shortest quiet time of live traffic (no live frame arriving or finishing) before a
  // probe frame may start, µs (twice the mean gap between live arrivals when that is longer).
  // Default: 100000 (100 ms).
  int64_t probe_idle_us = 100000;
  // Threads running forward passes (each runs one batch at a time). Default: 1.
  int inference_threads = 1;
};

enum class Priority { kLive, kBackground, kProbe };

// "live", "background", "probe" (the label of scat_queue_depth).
const char* PriorityName(Priority p);

struct BatchOutput {
  torch::Tensor disparity;  // (1, H, W) sigmoid disparity at the network size, CPU
  double queue_seconds = 0;
  double inference_seconds = 0;
  int batch_size = 0;
};

struct BatchJob {
  using Clock = Env::Clock;
  std::shared_ptr<const LoadedModel> model;  // the model `input` was preprocessed for
  torch::Tensor input;                       // (1, 3, H, W) float32 RGB [0, 1]
  Priority priority = Priority::kLive;
  Clock::time_point deadline = Clock::time_point::max();  // max = none
  std::function<bool()> is_cancelled;                     // may be empty
  std::promise<StatusOr<BatchOutput>> result;
  Clock::time_point enqueued{};  // set by Submit
};

class Batcher {
 public:
  // INVALID_ARGUMENT for non-positive sizes or thread counts. `metrics` may be null; it and
  // `env` (the clock) must outlive the batcher.
  static StatusOr<std::unique_ptr<Batcher>> Create(const BatcherOptions& options, EngineMetrics* metrics,
                                                   Env* env = Env::Default());
  ~Batcher();  // Stop()s

  // Queues a job. RESOURCE_EXHAUSTED when its queue is full, UNAVAILABLE after Stop(),
  // INVALID_ARGUMENT without a model or input. On error the job's promise is untouched.
  Status Submit(std::shared_ptr<BatchJob> job);

  // Completes queued jobs with UNAVAILABLE, lets running batches finish, joins the threads.
  void Stop();

  int queue_depth(Priority p) const;
  const BatcherOptions& options() const { return options_; }

 private:
  Batcher(BatcherOptions options, EngineMetrics* metrics, Env* env);
  void Loop();
  // Whether a probe job may start now (REQUIRES: mu_ held); else when to look again.
  bool ProbeMayRun(BatchJob::Clock::time_point* retry_at) const;
  // Takes the next batch (REQUIRES: mu_ held, a queue non-empty). Expired and cancelled
  // jobs are completed and left out.
  std::vector<std::shared_ptr<BatchJob>> TakeBatch(std::unique_lock<std::mutex>& lock);
  // Runs one batch; returns its forward time in seconds and sets `finished` to the clock
  // time its forward pass ended (read before any of its results is delivered).
  double Run(std::vector<std::shared_ptr<BatchJob>> batch, BatchJob::Clock::time_point* finished);
  void PublishDepths();  // REQUIRES: mu_ held

  const BatcherOptions options_;
  EngineMetrics* const metrics_;
  Env* const env_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::shared_ptr<BatchJob>> live_, background_, probe_;  // guarded by mu_
  bool stopped_ = false;                                              // guarded by mu_
  // Probe gating (all guarded by mu_): when a live frame last arrived and a live batch last
  // finished, live batches running now, the mean gap between live arrivals (seconds, an
  // exponential average; gaps capped at 10 s) and the mean forward time of one-frame batches.
  BatchJob::Clock::time_point last_arrival_{}, last_finish_{};
  int live_running_ = 0;
  double gap_ewma_ = 0;
  double single_forward_ewma_ = 0;
  std::vector<std::thread> threads_;
};

}  // namespace scat::serve
