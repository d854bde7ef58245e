#include "server/stress/stress_test.h"

#include <chrono>
#include <deque>

#include "core/corrupt/corruption.h"

namespace scat::serve {
namespace {

struct Case {
  std::string corruption;
  int severity;
};

FrameRequest BackgroundFrame(const cv::Mat& rgb, const StressTestSpec& spec) {
  FrameRequest r;
  r.image = rgb;
  r.order = PixelOrder::kRgb;
  r.priority = spec.priority;
  r.deadline = spec.deadline;
  r.is_cancelled = spec.is_cancelled;
  return r;
}

// Depth as the "disparity" EvaluateDisparity expects (depth = 1 / disparity).
cv::Mat InverseDepth(const cv::Mat& depth) {
  cv::Mat inv;
  cv::divide(1.0, depth, inv, CV_32F);
  return inv;
}

}  // namespace

Status ResolveStressSpec(StressTestSpec* spec) {
  if (spec->rgb.empty() || spec->rgb.type() != CV_8UC3)
    return InvalidArgumentError("stress test frame must be a non-empty 8-bit 3-channel image");
  const auto& all = corrupt::ListCorruptions();
  if (spec->corruptions.empty() || (spec->corruptions.size() == 1 && spec->corruptions[0] == "all")) {
    spec->corruptions.clear();
    for (const auto& c : all) spec->corruptions.push_back(c.name);
  } else {
    for (const auto& name : spec->corruptions) RETURN_IF_ERROR(corrupt::FindCorruption(name).status());
  }
  if (spec->severities.empty()) spec->severities = {1, 2, 3, 4, 5};
  for (int s : spec->severities)
    if (s < 1 || s > 5) return InvalidArgumentError("severity " + std::to_string(s) + " is outside 1-5");
  if (!spec->ground_truth.empty() &&
      (spec->ground_truth.type() != CV_32FC1 || spec->ground_truth.size() != spec->rgb.size()))
    return InvalidArgumentError("ground truth must be a depth map at the frame's size (" +
                                std::to_string(spec->rgb.cols) + "x" + std::to_string(spec->rgb.rows) + ")");
  return Status::Ok();
}

StatusOr<metrics::RobustnessSummary> SummarizeCases(const metrics::SeverityScore& clean_score,
                                                    const std::vector<std::string>& corruptions,
                                                    const std::vector<StressCaseResult>& cases,
                                                    bool against_ground_truth) {
  std::vector<metrics::CorruptionScores> scores;
  for (const auto& name : corruptions) {
    metrics::CorruptionScores cs;
    cs.corruption = name;
    for (const auto& cr : cases) {
      if (cr.corruption != name) continue;
      const metrics::DepthErrors& e = against_ground_truth ? *cr.vs_ground_truth : cr.vs_clean;
      cs.severities.push_back({e.abs_rel, e.a1});
    }
    scores.push_back(std::move(cs));
  }
  return metrics::ComputeRobustness(clean_score, scores);
}

StatusOr<StressTestResult> RunStressTest(const DepthEngine& engine, const StressTestSpec& spec,
                                         const StressProgressFn& progress) {
  const auto start = std::chrono::steady_clock::now();
  StressTestResult result;
  result.against_ground_truth = !spec.ground_truth.empty();

  ASSIGN_OR_RETURN(FrameResult clean, engine.Run(BackgroundFrame(spec.rgb, spec)));
  result.model = clean.model;
  metrics::EigenEvalOptions vs_clean_opts;
  vs_clean_opts.min_depth = 1e-6;
  vs_clean_opts.max_depth = 1e9;
  vs_clean_opts.eigen_crop = false;
  vs_clean_opts.median_scaling = true;
  const metrics::EigenEvalOptions vs_gt_opts;

  if (result.against_ground_truth) {
    ASSIGN_OR_RETURN(metrics::DepthErrors e,
                     metrics::EvaluateDisparity(spec.ground_truth, InverseDepth(clean.depth.depth), vs_gt_opts));
    result.clean_score = {e.abs_rel, e.a1};
  }

  std::vector<Case> cases;
  for (const auto& c : spec.corruptions)
    for (int s : spec.severities) cases.push_back({c, s});
  const int total = static_cast<int>(cases.size());

  corrupt::CorruptOptions copts;
  copts.seed = spec.seed;
  // Keep up to one batch of corrupted frames in the batcher while the next is corrupted.
  const size_t window = 8;
  std::deque<PendingFrame> pending;
  size_t next = 0;
  while (result.cases.size() < cases.size()) {
    while (next < cases.size() && pending.size() < window) {
      ASSIGN_OR_RETURN(cv::Mat corrupted, corrupt::Corrupt(spec.rgb, cases[next].corruption, cases[next].severity, copts));
      ASSIGN_OR_RETURN(PendingFrame p, engine.Submit(BackgroundFrame(corrupted, spec)));
      pending.push_back(std::move(p));
      ++next;
    }
    ASSIGN_OR_RETURN(FrameResult fr, engine.Finish(std::move(pending.front())));
    pending.pop_front();
    const Case& c = cases[result.cases.size()];
    StressCaseResult cr;
    cr.corruption = c.corruption;
    cr.severity = c.severity;
    const cv::Mat inv = InverseDepth(fr.depth.depth);
    ASSIGN_OR_RETURN(cr.vs_clean, metrics::EvaluateDisparity(clean.depth.depth, inv, vs_clean_opts));
    if (result.against_ground_truth) {
      ASSIGN_OR_RETURN(metrics::DepthErrors e, metrics::EvaluateDisparity(spec.ground_truth, inv, vs_gt_opts));
      cr.vs_ground_truth = e;
    }
    result.cases.push_back(cr);
    if (progress) progress(static_cast<int>(result.cases.size()), total, cr);
  }

  ASSIGN_OR_RETURN(result.summary,
                   SummarizeCases(result.clean_score, spec.corruptions, result.cases, result.against_ground_truth));
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace scat::serve
