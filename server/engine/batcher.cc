#include "server/engine/batcher.h"

#include <torch/torch.h>

#include <spdlog/spdlog.h>

#include "server/engine/engine_metrics.h"

namespace scat::serve {

namespace {
// How close to its deadline a cancelled job counts as expired (see where jobs are dropped).
constexpr auto kDeadlineSlack = std::chrono::milliseconds(250);
}  // namespace
namespace {

double SecondsBetween(BatchJob::Clock::time_point a, BatchJob::Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

StatusOr<std::unique_ptr<Batcher>> Batcher::Create(const BatcherOptions& options, EngineMetrics* metrics, Env* env) {
  if (env == nullptr) return InvalidArgumentError("batcher without an Env");
  if (options.max_batch_size < 1) return InvalidArgumentError("max_batch_size must be at least 1");
  if (options.max_queue_size < 1) return InvalidArgumentError("max_queue_size must be at least 1");
  if (options.max_background_queue_size < 1)
    return InvalidArgumentError("max_background_queue_size must be at least 1");
  if (options.inference_threads < 1) return InvalidArgumentError("inference_threads must be at least 1");
  if (options.max_queue_delay_us < 0) return InvalidArgumentError("max_queue_delay_us must not be negative");
  return std::unique_ptr<Batcher>(new Batcher(options, metrics, env));
}

Batcher::Batcher(BatcherOptions options, EngineMetrics* metrics, Env* env)
    : options_(options), metrics_(metrics), env_(env) {
  for (int i = 0; i < options_.inference_threads; ++i) threads_.emplace_back([this] { Loop(); });
}

Batcher::~Batcher() { Stop(); }

const char* PriorityName(Priority p) {
  switch (p) {
    case Priority::kLive:
      return "live";
    case Priority::kBackground:
      return "background";
    case Priority::kProbe:
      return "probe";
  }
  return "live";
}

Status Batcher::Submit(std::shared_ptr<BatchJob> job) {
  if (!job || !job->model || !job->input.defined()) return InvalidArgumentError("batch job without model or input");
  std::lock_guard<std::mutex> lock(mu_);
  if (stopped_) return UnavailableError("server is shutting down; not accepting frames");
  const bool live = job->priority == Priority::kLive;
  auto& q = live ? live_ : job->priority == Priority::kBackground ? background_ : probe_;
  const int cap = live ? options_.max_queue_size : options_.max_background_queue_size;
  if (static_cast<int>(q.size()) >= cap)
    return ResourceExhaustedError("request queue is full (" + std::to_string(cap) + " " +
                                  PriorityName(job->priority) +
                                  " frames waiting); retry with backoff or add capacity");
  job->enqueued = env_->Now();
  if (live) {
    if (last_arrival_ != BatchJob::Clock::time_point{}) {
      const double gap = std::min(10.0, SecondsBetween(last_arrival_, job->enqueued));
      gap_ewma_ = gap_ewma_ == 0 ? gap : 0.8 * gap_ewma_ + 0.2 * gap;
    }
    last_arrival_ = job->enqueued;
  }
  q.push_back(std::move(job));
  PublishDepths();
  // Threads wait on different conditions (a probe-gating wait ignores probe jobs): wake all.
  cv_.notify_all();
  return Status::Ok();
}

void Batcher::Stop() {
  std::vector<std::shared_ptr<BatchJob>> left;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_ && threads_.empty()) return;
    stopped_ = true;
    left.insert(left.end(), live_.begin(), live_.end());
    left.insert(left.end(), background_.begin(), background_.end());
    left.insert(left.end(), probe_.begin(), probe_.end());
    live_.clear();
    background_.clear();
    probe_.clear();
    PublishDepths();
  }
  cv_.notify_all();
  for (auto& job : left) job->result.set_value(UnavailableError("server shut down before the frame ran"));
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

int Batcher::queue_depth(Priority p) const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(p == Priority::kLive ? live_.size() : p == Priority::kBackground ? background_.size()
                                                                                          : probe_.size());
}

void Batcher::PublishDepths() {
  if (!metrics_) return;
  metrics_->SetQueueDepth("live", static_cast<int>(live_.size()));
  metrics_->SetQueueDepth("background", static_cast<int>(background_.size()));
  metrics_->SetQueueDepth("probe", static_cast<int>(probe_.size()));
}

bool Batcher::ProbeMayRun(BatchJob::Clock::time_point* retry_at) const {
  using Clock = BatchJob::Clock;
  const auto now = env_->Now();
  const auto since = [](double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  };
  if (live_running_ > 0) {  // looked at again when that batch finishes
    *retry_at = now + std::chrono::microseconds(options_.probe_idle_us);
    return false;
  }
  const double quiet_seconds = std::max(1e-6 * options_.probe_idle_us, 2 * gap_ewma_);
  const auto quiet_from = std::max(last_arrival_, last_finish_) + since(quiet_seconds);
  if (now >= quiet_from) return true;
  if (gap_ewma_ > 0 && single_forward_ewma_ > 0 &&
      now + since(1.25 * single_forward_ewma_) <= last_arrival_ + since(gap_ewma_))
    return true;  // fits before the next live frame is due
  *retry_at = quiet_from;
  return false;
}

void Batcher::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    cv_.wait(lock, [this] { return stopped_ || !live_.empty() || !background_.empty() || !probe_.empty(); });
    if (stopped_) return;
    if (live_.empty() && background_.empty()) {
      // Only probe frames wait: they start once live traffic has been quiet long enough.
      BatchJob::Clock::time_point retry_at;
      if (!ProbeMayRun(&retry_at)) {
        env_->WaitUntil(cv_, lock, retry_at, [this] { return stopped_ || !live_.empty() || !background_.empty(); });
        continue;
      }
    }
    auto batch = TakeBatch(lock);
    if (batch.empty()) continue;
    const bool live = batch.front()->priority == Priority::kLive;
    const bool single = batch.size() == 1;
    if (live) ++live_running_;
    lock.unlock();
    BatchJob::Clock::time_point finished;
    const double seconds = Run(std::move(batch), &finished);
    lock.lock();
    if (single) single_forward_ewma_ = single_forward_ewma_ == 0 ? seconds : 0.8 * single_forward_ewma_ + 0.2 * seconds;
    if (live) {
      --live_running_;
      last_finish_ = finished;
      cv_.notify_all();  // a thread waiting to run a probe frame looks again
    }
  }
}

std::vector<std::shared_ptr<BatchJob>> Batcher::TakeBatch(std::unique_lock<std::mutex>& lock) {
  const bool probe_only = live_.empty() && background_.empty();
  // Probe frames run one per forward pass, so that a live frame arriving meanwhile waits
  // for one frame's pass at most.
  const size_t max = probe_only ? 1 : static_cast<size_t>(options_.max_batch_size);
  if (options_.max_queue_delay_us > 0 && !probe_only) {
    // Wait for the batch to fill, at most until the oldest frame has waited the delay.
    const auto& oldest = !live_.empty() ? live_.front() : background_.front();
    const auto until = oldest->enqueued + std::chrono::microseconds(options_.max_queue_delay_us);
    env_->WaitUntil(cv_, lock, until, [&] { return stopped_ || live_.size() + background_.size() >= max; });
    if (stopped_ || (live_.empty() && background_.empty())) return {};
  }
  std::vector<std::shared_ptr<BatchJob>> batch, dropped;
  std::shared_ptr<const LoadedModel> model;
  const auto now = env_->Now();
  std::vector<std::deque<std::shared_ptr<BatchJob>>*> queues;
  if (probe_only) queues = {&probe_};
  else queues = {&live_, &background_};
  for (auto* q : queues) {
    while (!q->empty() && batch.size() < max) {
      auto& job = q->front();
      // One forward pass runs one network: a job for another model (a reload happened) waits
      // for the next batch.
      if (model && job->model != model) break;
      std::shared_ptr<BatchJob> j = std::move(job);
      q->pop_front();
      if ((j->is_cancelled && j->is_cancelled()) || j->deadline <= now) {
        dropped.push_back(std::move(j));
        continue;
      }
      model = j->model;
      batch.push_back(std::move(j));
    }
  }
  PublishDepths();
  if (!dropped.empty()) {
    lock.unlock();
    for (auto& j : dropped) {
      const double waited_ms = 1000 * SecondsBetween(j->enqueued, now);
      // An expired deadline also cancels the call server-side: report the deadline. The
      // client's own deadline passes first (the server's copy is later by the transit time)
      // and its cancellation arrives before ours expires, so a cancellation close to the
      // deadline is the deadline too.
      if (j->deadline <= now + kDeadlineSlack)
        j->result.set_value(DeadlineExceededError("deadline expired after " + std::to_string(waited_ms) +
                                                  " ms in the queue, before inference"));
      else
        j->result.set_value(CancelledError("call cancelled by the client while queued"));
    }
    lock.lock();
  }
  return batch;
}

double Batcher::Run(std::vector<std::shared_ptr<BatchJob>> batch, BatchJob::Clock::time_point* finished) {
  const auto start = env_->Now();
  std::vector<torch::Tensor> inputs;
  inputs.reserve(batch.size());
  for (auto& j : batch) inputs.push_back(j->input);
  StatusOr<torch::Tensor> disp = InternalError("not run");
  try {
    torch::Tensor input = inputs.size() == 1 ? inputs[0] : torch::cat(inputs, 0);
    disp = batch.front()->model->estimator->model().Predict(input);
    if (disp.ok() && (!disp->defined() || disp->dim() < 1 || disp->size(0) != static_cast<int64_t>(batch.size())))
      disp = InternalError("the model returned " +
                           (disp->defined() ? "shape " + c10::str(disp->sizes()) : std::string("nothing")) + " for " +
                           std::to_string(batch.size()) + " frames");
    if (disp.ok()) *disp = disp->to(torch::kCPU);
  } catch (const c10::Error& e) {
    disp = InternalError(std::string("batching failed: ") + e.what_without_backtrace());
  } catch (const std::exception& e) {  // std::bad_alloc among them: fail the batch, keep serving
    disp = InternalError(std::string("batching failed: ") + e.what());
  } catch (...) {
    disp = InternalError("batching failed with an unknown exception");
  }
  // The finish time is read before any result is delivered: whoever sees a result and then
  // looks at the clock sees a time at or after it.
  *finished = env_->Now();
  const double inference_seconds = SecondsBetween(start, *finished);
  const int n = static_cast<int>(batch.size());
  if (metrics_) metrics_->BatchRan(n, inference_seconds);
  if (!disp.ok())
    spdlog::error("event=forward_failed frames={} code={} message=\"{}\"", n, StatusCodeName(disp.status().code()),
                  disp.status().message());
  // Every result is made before the first is delivered, and the batch's tensors are let go:
  // once a caller has its result it may drop the last reference to what its view shares with
  // the batch (the storage, the version counter), and this thread must not touch those after.
  std::vector<StatusOr<BatchOutput>> results;
  results.reserve(n);
  for (int i = 0; i < n; ++i) {
    const double queue_seconds = SecondsBetween(batch[i]->enqueued, start);
    if (metrics_) metrics_->QueueWait(queue_seconds);
    if (!disp.ok()) {
      results.push_back(disp.status());
      continue;
    }
    BatchOutput out;
    out.disparity = (*disp)[i];  // already on the CPU
    out.queue_seconds = queue_seconds;
    out.inference_seconds = inference_seconds;
    out.batch_size = n;
    results.push_back(std::move(out));
  }
  disp = InternalError("delivered");
  inputs.clear();
  for (int i = 0; i < n; ++i) batch[i]->result.set_value(std::move(results[i]));
  return inference_seconds;
}

}  // namespace scat::serve
