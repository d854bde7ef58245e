// LiveProbe: the continuous robustness probe. Every interval it runs a configured subset of
// the KITTI-C corruptions over a folder of canary frames, through the same stress-test code
// as the StressTest RPC (RunStressTest, over core/metrics/robustness_sweep) but at the batcher's lowest
// priority (Priority::kProbe: one frame per forward pass, only when live traffic is quiet),
// publishes mRR, mCE and per-corruption RR / CE as gauges, keeps the latest result for the
// GetProbeResults RPC, and logs a warning when mRR falls below a threshold.
//
// With several canary frames, each (corruption, severity) case's errors are averaged over
// the frames before scoring (as RoboDepth averages over a data set). A canary frame
// `<stem>.png` with a uint16 depth PNG `<stem>_depth.png` beside it (metres x 256) is scored
// against that ground truth when every canary has one; otherwise against the clean
// prediction (DEE_clean = 0, so RR = 1 - DEE and CE is not comparable to published tables).
//
// The probe's thread runs at the lowest CPU priority (nice 19), so corrupting and scoring
// frames yields the cores to request handlers.
//
// Thread-safety: Latest() and RunOnce() may be called from any thread; runs are serialised.
// The probe does not own the engine or the metrics; both must outlive it (Stop() first).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/util/status.h"
#include "server/engine/depth_engine.h"
#include "server/stress/stress_test.h"

namespace scat::serve {

class MetricsReporter;

struct ProbeOptions {
  // Seconds from the end of one probe run to the start of the next; 0 turns the probe off.
  // Default: 0 (off).
  double interval_seconds = 0;
  // Folder of canary frames (PNG/JPEG, name order; `*_depth.png` files are ground truth,
  // not frames). Empty: the probe is skipped (logged once). Default: empty.
  std::string canary_dir;
  // At most this many canary frames (the first in name order). Default: 4.
  int max_canary_frames = 4;
  // Corruptions (names of core/corrupt; "all" = the 18). Default: one of each group that is
  // cheap to compute: fog, motion_blur, gaussian_noise, jpeg_compression.
  std::vector<std::string> corruptions = {"fog", "motion_blur", "gaussian_noise", "jpeg_compression"};
  // Severities 1-5. Default: 1, 3, 5.
  std::vector<int> severities = {1, 3, 5};
  // A warning is logged when mRR (x100, as reported) falls below this; 0 = never. Default: 0.
  double min_mrr = 0;
  // Seed of the corruptions. Default: 42 (KITTI-C's).
  uint32_t seed = 42;

  // INVALID_ARGUMENT for a negative interval, max_canary_frames < 1, or lists that
  // metrics::ResolveSweep refuses (an unknown or repeated corruption, a severity outside 1-5
  // or repeated), with the context "probe".
  Status Validate() const;
};

struct ProbeResult {
  StressTestResult result;  // averaged over the canaries; result.cases hold the means
  int canary_frames = 0;
  std::string finished_at;  // ISO 8601 UTC
  double finished_unix_seconds = 0;
  int64_t run = 0;  // 1 for the first successful run
};

class LiveProbe {
 public:
  // Whether frames may be sent now (the server is ready and not draining).
  using ReadyFn = std::function<bool()>;

  // INVALID_ARGUMENT for bad options. Starts the probe's thread when interval_seconds > 0
  // and a canary folder is configured. `metrics` may be null.
  static StatusOr<std::unique_ptr<LiveProbe>> Create(const ProbeOptions& options, const DepthEngine* engine,
                                                     MetricsReporter* metrics, ReadyFn ready);
  ~LiveProbe();  // Stop()s

  // Asks the thread to end without waiting: the run in progress gives up at its next frame
  // (queued frames are dropped as cancelled, or answered UNAVAILABLE by a stopped batcher).
  void RequestStop();
  // RequestStop() and joins the thread. Idempotent.
  void Stop();

  // One probe run now (the thread's body; tests and benchmarks call it directly). Errors:
  // FAILED_PRECONDITION without canary frames (none configured, or none readable in the
  // folder), the stress test's errors (a dropped frame, an engine failure).
  StatusOr<ProbeResult> RunOnce();

  // The latest successful run, or UNAVAILABLE saying why there is none: the probe is off,
  // has no canary folder, or has not finished a run yet (with the last failure, if any).
  StatusOr<ProbeResult> Latest() const;

  const ProbeOptions& options() const { return options_; }

 private:
  LiveProbe(ProbeOptions options, const DepthEngine* engine, MetricsReporter* metrics, ReadyFn ready);
  void Loop();

  const ProbeOptions options_;
  const DepthEngine* engine_;
  MetricsReporter* const metrics_;
  const ReadyFn ready_;
  std::mutex run_mu_;  // serialises RunOnce
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;                    // guarded by mu_
  std::shared_ptr<const ProbeResult> latest_;  // guarded by mu_
  std::string last_error_;               // guarded by mu_
  int64_t runs_ = 0;                     // guarded by mu_
  std::thread thread_;
};

// Averages per-frame stress results of the same cases (those of `sweep`, in
// metrics::SweepCases order) into one and scores it with SummarizeCases. INVALID_ARGUMENT for no
// results or results whose cases differ.
StatusOr<StressTestResult> AverageStressResults(const std::vector<StressTestResult>& per_frame,
                                                const metrics::SweepSpec& sweep);

}  // namespace scat::serve
