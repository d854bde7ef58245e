#include "server/probe/live_probe.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>

#include "core/metrics/robustness_sweep.h"
#include "core/io/image.h"
#include "server/metrics/metrics_reporter.h"

namespace scat::serve {
namespace fs = std::filesystem;

namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

struct Canary {
  std::string path;
  cv::Mat rgb;
  cv::Mat ground_truth;  // empty when none
};

// The canary frames of `dir` (name order, at most `max`), with their ground truth when a
// `<stem>_depth.png` is beside every one of them.
StatusOr<std::vector<Canary>> LoadCanaries(const std::string& dir, int max) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return FailedPreconditionError("canary folder " + dir + " is not a directory");
  std::vector<std::string> paths;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file()) continue;
    std::string name = e.path().filename().string();
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
    if (EndsWith(lower, "_depth.png")) continue;
    if (EndsWith(lower, ".png") || EndsWith(lower, ".jpg") || EndsWith(lower, ".jpeg"))
      paths.push_back(e.path().string());
  }
  std::sort(paths.begin(), paths.end());
  if (static_cast<int>(paths.size()) > max) paths.resize(max);
  if (paths.empty()) return FailedPreconditionError("no canary images (.png, .jpg) in " + dir);
  std::vector<Canary> out;
  bool all_gt = true;
  for (const auto& p : paths) {
    Canary c;
    c.path = p;
    ASSIGN_OR_RETURN(cv::Mat bgr, ReadImage(p));
    cv::cvtColor(bgr, c.rgb, cv::COLOR_BGR2RGB);
    const fs::path gt = fs::path(p).parent_path() / (fs::path(p).stem().string() + "_depth.png");
    if (fs::exists(gt)) {
      cv::Mat png = cv::imread(gt.string(), cv::IMREAD_UNCHANGED);
      if (png.type() == CV_16UC1 && png.size() == c.rgb.size()) png.convertTo(c.ground_truth, CV_32F, 1.0 / 256);
      else spdlog::warn("event=probe_ground_truth_ignored file={} reason=\"not a 16-bit PNG at the frame's size\"",
                        gt.string());
    }
    all_gt = all_gt && !c.ground_truth.empty();
    out.push_back(std::move(c));
  }
  if (!all_gt)
    for (auto& c : out) c.ground_truth.release();
  return out;
}

std::string IsoUtc(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

metrics::DepthErrors Add(metrics::DepthErrors a, const metrics::DepthErrors& b, double w) {
  a.abs_rel += w * b.abs_rel;
  a.sq_rel += w * b.sq_rel;
  a.rmse += w * b.rmse;
  a.rmse_log += w * b.rmse_log;
  a.a1 += w * b.a1;
  a.a2 += w * b.a2;
  a.a3 += w * b.a3;
  return a;
}

}  // namespace

Status ProbeOptions::Validate() const {
  if (interval_seconds < 0) return InvalidArgumentError("probe.interval_seconds must not be negative");
  if (max_canary_frames < 1) return InvalidArgumentError("probe.max_canary_frames must be at least 1");
  if (corruptions.empty()) return InvalidArgumentError("probe.corruptions must name at least one corruption");
  return metrics::ResolveSweep(corruptions, severities).status().WithContext("probe");
}

StatusOr<StressTestResult> AverageStressResults(const std::vector<StressTestResult>& per_frame,
                                                const metrics::SweepSpec& sweep) {
  if (per_frame.empty()) return InvalidArgumentError("no stress results to average");
  StressTestResult avg;
  const StressTestResult& first = per_frame.front();
  avg.against_ground_truth = first.against_ground_truth;
  avg.model = first.model;
  avg.cases = first.cases;
  const double w = 1.0 / per_frame.size();
  for (auto& c : avg.cases) {
    c.vs_clean = {};
    if (c.vs_ground_truth) c.vs_ground_truth = metrics::DepthErrors{};
  }
  avg.clean_score = {0, 0};
  for (const auto& r : per_frame) {
    if (r.cases.size() != avg.cases.size() || r.against_ground_truth != avg.against_ground_truth)
      return InvalidArgumentError("stress results of different cases cannot be averaged");
    avg.clean_score.abs_rel += w * r.clean_score.abs_rel;
    avg.clean_score.a1 += w * r.clean_score.a1;
    avg.seconds += r.seconds;
    for (size_t i = 0; i < r.cases.size(); ++i) {
      if (r.cases[i].corruption != avg.cases[i].corruption || r.cases[i].severity != avg.cases[i].severity)
        return InvalidArgumentError("stress results of different cases cannot be averaged");
      avg.cases[i].vs_clean = Add(avg.cases[i].vs_clean, r.cases[i].vs_clean, w);
      if (avg.against_ground_truth)
        avg.cases[i].vs_ground_truth = Add(*avg.cases[i].vs_ground_truth, *r.cases[i].vs_ground_truth, w);
    }
  }
  ASSIGN_OR_RETURN(avg.summary, SummarizeCases(avg.clean_score, sweep, avg.cases, avg.against_ground_truth));
  return avg;
}

StatusOr<std::unique_ptr<LiveProbe>> LiveProbe::Create(const ProbeOptions& options, const DepthEngine* engine,
                                                       MetricsReporter* metrics, ReadyFn ready) {
  RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<LiveProbe> p(new LiveProbe(options, engine, metrics, std::move(ready)));
  if (options.interval_seconds <= 0) {
    spdlog::info("event=probe_off reason=\"probe.interval_seconds = 0\"");
  } else if (options.canary_dir.empty()) {
    spdlog::info("event=probe_skipped reason=\"no canary frames configured (probe.canary_dir)\"");
  } else {
    spdlog::info("event=probe_on interval_s={} canary_dir={} corruptions={} severities={}", options.interval_seconds,
                 options.canary_dir, options.corruptions.size(), options.severities.size());
    p->thread_ = std::thread([raw = p.get()] { raw->Loop(); });
  }
  return p;
}

LiveProbe::LiveProbe(ProbeOptions options, const DepthEngine* engine, MetricsReporter* metrics, ReadyFn ready)
    : options_(std::move(options)), engine_(engine), metrics_(metrics), ready_(std::move(ready)) {}

LiveProbe::~LiveProbe() { Stop(); }

void LiveProbe::RequestStop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
}

void LiveProbe::Stop() {
  RequestStop();
  if (thread_.joinable()) thread_.join();
}

void LiveProbe::Loop() {
  // Lowest CPU priority for this thread only (Linux: nice is per thread).
  setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 19);
  using Clock = std::chrono::steady_clock;
  const auto interval = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.interval_seconds));
  auto next = Clock::now();  // the first run as soon as the server is ready
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    if (cv_.wait_until(lock, next, [&] { return stop_; })) break;
    if (ready_ && !ready_()) {  // loading, reloading or draining: look again soon
      next = Clock::now() + std::min<Clock::duration>(interval, std::chrono::seconds(1));
      continue;
    }
    lock.unlock();
    (void)RunOnce();  // failures are logged and counted by RunOnce
    lock.lock();
    next = Clock::now() + interval;
  }
}

StatusOr<ProbeResult> LiveProbe::RunOnce() {
  std::lock_guard<std::mutex> serial(run_mu_);
  const auto start = std::chrono::steady_clock::now();
  auto fail = [&](const Status& s) -> Status {
    {
      std::lock_guard<std::mutex> lock(mu_);
      last_error_ = s.ToString();
    }
    bool stopping;
    {
      std::lock_guard<std::mutex> lock(mu_);
      stopping = stop_;
    }
    if (stopping) {  // the server is shutting down: the run was cut short on purpose
      spdlog::info("event=probe_stopped reason=\"server stopping\"");
      return s;
    }
    if (metrics_) metrics_->ProbeFailed(StatusCodeName(s.code()));
    spdlog::warn("event=probe_failed code={} message=\"{}\"", StatusCodeName(s.code()), s.message());
    return s;
  };
  if (options_.canary_dir.empty())
    return fail(FailedPreconditionError("no canary frames configured (probe.canary_dir)"));
  auto canaries = LoadCanaries(options_.canary_dir, options_.max_canary_frames);
  if (!canaries.ok()) return fail(canaries.status());

  StressTestSpec base;
  base.corruptions = options_.corruptions;
  base.severities = options_.severities;
  base.seed = options_.seed;
  base.priority = Priority::kProbe;
  base.is_cancelled = [this] {
    std::lock_guard<std::mutex> lock(mu_);
    return stop_;
  };
  std::vector<StressTestResult> per_frame;
  metrics::SweepSpec sweep;
  for (const Canary& c : *canaries) {
    StressTestSpec spec = base;
    spec.rgb = c.rgb;
    spec.ground_truth = c.ground_truth;
    if (Status s = ResolveStressSpec(&spec); !s.ok()) return fail(s.WithContext(c.path));
    sweep = {spec.corruptions, spec.severities};
    auto r = RunStressTest(*engine_, spec);
    if (!r.ok()) return fail(r.status().WithContext("probe of " + c.path));
    // A reload between frames would mix models: start again next time.
    if (!per_frame.empty() && r->model != per_frame.front().model)
      return fail(Status(StatusCode::kAborted, "the model changed during the probe run; results discarded"));
    per_frame.push_back(std::move(r).value());
  }
  auto avg = AverageStressResults(per_frame, sweep);
  if (!avg.ok()) return fail(avg.status());

  auto out = std::make_shared<ProbeResult>();
  out->result = std::move(avg).value();
  out->result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out->canary_frames = static_cast<int>(canaries->size());
  const auto now = std::chrono::system_clock::now();
  out->finished_at = IsoUtc(now);
  out->finished_unix_seconds = std::chrono::duration<double>(now.time_since_epoch()).count();
  {
    std::lock_guard<std::mutex> lock(mu_);
    out->run = ++runs_;
    latest_ = out;
    last_error_.clear();
  }
  if (metrics_) metrics_->ProbeDone(out->result, out->finished_unix_seconds, out->canary_frames);
  const auto& s = out->result.summary;
  const std::string model = out->result.model ? out->result.model->identity.version : "unknown";
  spdlog::info("event=probe_done run={} frames={} cases={} mrr={:.2f} mce={:.2f} reference={} model_version={} "
               "seconds={:.2f}",
               out->run, out->canary_frames, out->result.cases.size(), s.mrr, s.mce,
               out->result.against_ground_truth ? "ground_truth" : "clean_prediction", model, out->result.seconds);
  if (options_.min_mrr > 0 && s.mrr < options_.min_mrr)
    spdlog::warn("event=probe_mrr_low mrr={:.2f} threshold={:.2f} model_version={}", s.mrr, options_.min_mrr, model);
  return *out;
}

StatusOr<ProbeResult> LiveProbe::Latest() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (latest_) return *latest_;
  if (options_.interval_seconds <= 0 && last_error_.empty())
    return UnavailableError("the live robustness probe is off (probe.interval_seconds = 0)");
  if (options_.canary_dir.empty())
    return UnavailableError("the live robustness probe is skipped: no canary frames configured (probe.canary_dir)");
  std::string msg = "no live robustness probe has finished yet";
  if (!last_error_.empty()) msg += "; the last attempt failed: " + last_error_;
  return UnavailableError(msg);
}

}  // namespace scat::serve
