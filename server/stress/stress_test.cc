#include "server/stress/stress_test.h"

#include <chrono>
#include <deque>

#include "core/corrupt/corruption.h"
#include "core/metrics/robustness_sweep.h"

namespace scat::serve {
namespace {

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
  ASSIGN_OR_RETURN(metrics::SweepSpec sweep, metrics::ResolveSweep(spec->corruptions, spec->severities));
  spec->corruptions = std::move(sweep.corruptions);
  spec->severities = std::move(sweep.severities);
  if (!spec->ground_truth.empty() &&
      (spec->ground_truth.type() != CV_32FC1 || spec->ground_truth.size() != spec->rgb.size()))
    return InvalidArgumentError("ground truth must be a depth map at the frame's size (" +
                                std::to_string(spec->rgb.cols) + "x" + std::to_string(spec->rgb.rows) + ")");
  return Status::Ok();
}

StatusOr<metrics::RobustnessSummary> SummarizeCases(const metrics::SeverityScore& clean_score,
                                                    const metrics::SweepSpec& sweep,
                                                    const std::vector<StressCaseResult>& cases,
                                                    bool against_ground_truth) {
  std::vector<metrics::SeverityScore> scores;
  for (const auto& cr : cases) {
    const metrics::DepthErrors& e = against_ground_truth ? *cr.vs_ground_truth : cr.vs_clean;
    scores.push_back({e.abs_rel, e.a1});
  }
  return metrics::SummarizeSweep(clean_score, sweep, scores);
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

  const metrics::SweepSpec sweep{spec.corruptions, spec.severities};
  const std::vector<metrics::SweepCase> cases = metrics::SweepCases(sweep);
  corrupt::CorruptOptions copts;
  copts.seed = spec.seed;
  // Keep up to one batch of corrupted frames in the batcher while the next is corrupted.
  std::deque<PendingFrame> pending;
  std::function<Status(size_t)> submit = [&](size_t i) -> Status {
    ASSIGN_OR_RETURN(cv::Mat corrupted, corrupt::Corrupt(spec.rgb, cases[i].corruption, cases[i].severity, copts));
    ASSIGN_OR_RETURN(PendingFrame p, engine.Submit(BackgroundFrame(corrupted, spec)));
    pending.push_back(std::move(p));
    return Status::Ok();
  };
  std::function<StatusOr<StressCaseResult>(size_t)> finish = [&](size_t i) -> StatusOr<StressCaseResult> {
    ASSIGN_OR_RETURN(FrameResult fr, engine.Finish(std::move(pending.front())));
    pending.pop_front();
    StressCaseResult cr;
    cr.corruption = cases[i].corruption;
    cr.severity = cases[i].severity;
    const cv::Mat inv = InverseDepth(fr.depth.depth);
    ASSIGN_OR_RETURN(cr.vs_clean, metrics::EvaluateDisparity(clean.depth.depth, inv, vs_clean_opts));
    if (result.against_ground_truth) {
      ASSIGN_OR_RETURN(metrics::DepthErrors e, metrics::EvaluateDisparity(spec.ground_truth, inv, vs_gt_opts));
      cr.vs_ground_truth = e;
    }
    return cr;
  };
  std::function<void(size_t, size_t, const StressCaseResult&)> report;
  if (progress)
    report = [&](size_t done, size_t total, const StressCaseResult& last) {
      progress(static_cast<int>(done), static_cast<int>(total), last);
    };
  ASSIGN_OR_RETURN(result.cases, metrics::RunSweep(cases, 8, submit, finish, report));

  ASSIGN_OR_RETURN(result.summary,
                   SummarizeCases(result.clean_score, sweep, result.cases, result.against_ground_truth));
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace scat::serve
