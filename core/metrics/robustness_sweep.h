// One robustness sweep over KITTI-C's corruptions: which cases to run, the loop that scores
// each case through the caller's prediction path, and RoboDepth's summary of the scores.
// scat-eval --corruptions, the StressTest RPC and the live probe all resolve, loop and
// summarise with this module, so one request gives the same cases, order and numbers
// through each of them.
//
// The rules, the same for every door:
// - corruptions: empty or {"all"} = all 18; each name checked (INVALID_ARGUMENT naming the
//   unknown one and the known ones); a name given twice is refused; cases run and are
//   reported in RoboDepth's Table 1 order (brightness ... jpeg_compression) whatever the
//   order asked;
// - severities: empty = 1..5; each in 1..5 and given once; kept in the order given.
//
// Thread-safety: pure functions; RunSweep calls the caller's functions on the calling thread.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/metrics/robustness.h"
#include "core/util/status.h"

namespace scat::metrics {

struct SweepSpec {
  std::vector<std::string> corruptions;  // Table 1 order, each once
  std::vector<int> severities;           // 1..5, each once, as given
};

struct SweepCase {
  std::string corruption;
  int severity = 0;
  // "fog severity 3": the context of a case's error.
  std::string Name() const;
};

// Applies the rules above to lists as a request or a config holds them.
StatusOr<SweepSpec> ResolveSweep(const std::vector<std::string>& corruptions, const std::vector<int>& severities);

// The text forms of the command lines: "all" or "fog, motion_blur"; "all", "1-5", "1,3,5" or
// "1-2,5". Empty = all. INVALID_ARGUMENT as ResolveSweep, and for text that is not a list.
StatusOr<std::vector<std::string>> ParseCorruptionList(std::string_view list);
StatusOr<std::vector<int>> ParseSeverityList(std::string_view list);

// The cases of a resolved spec, corruption-major.
std::vector<SweepCase> SweepCases(const SweepSpec& spec);

// The case loop. start(i) begins case i (e.g. corrupts a frame and queues it) and runs at most
// `window` cases ahead of finish(i), which returns case i's result; window 1 (or 0) runs one
// case at a time. progress(done, total, result) follows each finished case. The first error
// stops the loop and is returned with the case's name as context.
template <typename Result>
StatusOr<std::vector<Result>> RunSweep(const std::vector<SweepCase>& cases, size_t window,
                                       const std::function<Status(size_t)>& start,
                                       const std::function<StatusOr<Result>(size_t)>& finish,
                                       const std::function<void(size_t, size_t, const Result&)>& progress = {}) {
  if (window == 0) window = 1;
  std::vector<Result> results;
  results.reserve(cases.size());
  size_t started = 0;
  while (results.size() < cases.size()) {
    while (started < cases.size() && started < results.size() + window) {
      if (Status s = start(started); !s.ok()) return s.WithContext(cases[started].Name());
      ++started;
    }
    const size_t i = results.size();
    StatusOr<Result> r = finish(i);
    if (!r.ok()) return r.status().WithContext(cases[i].Name());
    results.push_back(std::move(*r));
    if (progress) progress(results.size(), cases.size(), results.back());
  }
  return results;
}

// RoboDepth's DEE / CE / RR and mCE / mRR: scores[i] is the score of SweepCases(spec)[i].
// INVALID_ARGUMENT when the counts differ, and as ComputeRobustness.
StatusOr<RobustnessSummary> SummarizeSweep(const SeverityScore& clean, const SweepSpec& spec,
                                           const std::vector<SeverityScore>& scores,
                                           const DeeTable& reference = MonoDepth2DeeTable());

}  // namespace scat::metrics
