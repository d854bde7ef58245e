// The on-request robustness stress test of one frame: the clean prediction, then every
// (corruption, severity) asked for (metrics::RunSweep, the case loop scat-eval uses too)
// through the same batcher at background priority, each
// corrupted prediction scored against the clean prediction (and against ground truth when
// given), and RoboDepth's DEE / CE / RR and mCE / mRR over the corruptions asked for.
//
// Scoring: against the clean prediction, no crop, per-image median scaling (the clean
// prediction scores abs_rel 0, δ<1.25 = 1, so DEE_clean = 0); against ground truth, the
// Eigen protocol of core/metrics (crop, 1e-3..80 m, median scaling). CE is normalised by
// RoboDepth's MonoDepth2 table; it is meaningful against ground truth only.
//
// Thread-safety: RunStressTest may be called concurrently (it only shares the engine).
#pragma once

#include <opencv2/core.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/metrics/depth_errors.h"
#include "core/metrics/robustness.h"
#include "core/metrics/robustness_sweep.h"
#include "server/engine/depth_engine.h"

namespace scat::serve {

struct StressTestSpec {
  cv::Mat rgb;           // the frame, 8-bit RGB
  cv::Mat ground_truth;  // CV_32FC1 metres at the frame's size, 0 = invalid; empty = none
  // Corruption names; empty or {"all"} = all 18. ResolveStressSpec applies the rules of
  // every robustness sweep (core/metrics/robustness_sweep.h): each name once, run and
  // reported in RoboDepth's Table 1 order.
  std::vector<std::string> corruptions;
  // 1..5, each once, in the order given; empty = all five.
  std::vector<int> severities;
  // Seed of the corruptions' random streams. Default: 42 (KITTI-C's).
  uint32_t seed = 42;
  BatchJob::Clock::time_point deadline = BatchJob::Clock::time_point::max();
  std::function<bool()> is_cancelled;  // may be empty
  // Batcher priority of the frames: kBackground for the StressTest RPC, kProbe for the live
  // probe. Default: kBackground.
  Priority priority = Priority::kBackground;
};

struct StressCaseResult {
  std::string corruption;
  int severity = 0;
  metrics::DepthErrors vs_clean;
  std::optional<metrics::DepthErrors> vs_ground_truth;
};

struct StressTestResult {
  std::vector<StressCaseResult> cases;  // corruption-major, severities ascending
  metrics::RobustnessSummary summary;
  bool against_ground_truth = false;
  // abs_rel and a1 of the clean prediction against ground truth ({0, 1} without it).
  metrics::SeverityScore clean_score{0.0, 1.0};
  std::shared_ptr<const LoadedModel> model;  // the model of the clean prediction
  double seconds = 0;
};

// Resolves the corruptions and severities with metrics::ResolveSweep: INVALID_ARGUMENT
// naming the unknown or repeated corruption or the severity outside 1-5 or repeated; also
// INVALID_ARGUMENT for a ground truth that is not CV_32FC1 at the frame's size.
Status ResolveStressSpec(StressTestSpec* spec);

using StressProgressFn = std::function<void(int done, int total, const StressCaseResult& last)>;

// RoboDepth's DEE / CE / RR and mCE / mRR of the scored cases of `sweep` (in
// metrics::SweepCases order): metrics::SummarizeSweep of the cases' errors against ground
// truth when `against_ground_truth`, else against the clean prediction. INVALID_ARGUMENT
// when the cases do not match the sweep.
StatusOr<metrics::RobustnessSummary> SummarizeCases(const metrics::SeverityScore& clean_score,
                                                    const metrics::SweepSpec& sweep,
                                                    const std::vector<StressCaseResult>& cases,
                                                    bool against_ground_truth);

// REQUIRES: ResolveStressSpec(spec) succeeded. Errors of the engine (a case whose frame
// expired or was cancelled fails the whole test) and of the metrics.
StatusOr<StressTestResult> RunStressTest(const DepthEngine& engine, const StressTestSpec& spec,
                                         const StressProgressFn& progress = {});

}  // namespace scat::serve
