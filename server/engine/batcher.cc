#include "server/engine/batcher.h"

#include <torch/torch.h>

#include <spdlog/spdlog.h>

#include "server/metrics/metrics_reporter.h"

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

StatusOr<std::unique_ptr<Batcher>> Batcher::Create(const BatcherOptions& options, MetricsReporter* metrics) {
  if (options.max_batch_size < 1) return InvalidArgumentError("max_batch_size must be at least 1");
  if (options.max_queue_size < 1) return InvalidArgumentError("max_queue_size must be at least 1");
  if (options.max_background_queue_size < 1)
    return InvalidArgumentError("max_background_queue_size must be at least 1");
  if (options.inference_threads < 1) return InvalidArgumentError("inference_threads must be at least 1");
  if (options.max_queue_delay_us < 0) return InvalidArgumentError("max_queue_delay_us must not be negative");
  return std::unique_ptr<Batcher>(new Batcher(options, metrics));
}

Batcher::Batcher(BatcherOptions options, MetricsReporter* metrics) : options_(options), metrics_(metrics) {
  for (int i = 0; i < options_.inference_threads; ++i) threads_.emplace_back([this] { Loop(); });
}

Batcher::~Batcher() { Stop(); }

Status Batcher::Submit(std::shared_ptr<BatchJob> job) {
  if (!job || !job->model || !job->input.defined()) return InvalidArgumentError("batch job without model or input");
  std::lock_guard<std::mutex> lock(mu_);
  if (stopped_) return UnavailableError("server is shutting down; not accepting frames");
  const bool live = job->priority == Priority::kLive;
  auto& q = live ? live_ : background_;
  const int cap = live ? options_.max_queue_size : options_.max_background_queue_size;
  if (static_cast<int>(q.size()) >= cap)
    return ResourceExhaustedError("request queue is full (" + std::to_string(cap) + " " +
                                  (live ? "live" : "background") +
                                  " frames waiting); retry with backoff or add capacity");
  job->enqueued = BatchJob::Clock::now();
  q.push_back(std::move(job));
  PublishDepths();
  cv_.notify_one();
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
    live_.clear();
    background_.clear();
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
  return static_cast<int>(p == Priority::kLive ? live_.size() : background_.size());
}

void Batcher::PublishDepths() {
  if (!metrics_) return;
  metrics_->SetQueueDepth("live", static_cast<int>(live_.size()));
  metrics_->SetQueueDepth("background", static_cast<int>(background_.size()));
}

void Batcher::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    cv_.wait(lock, [this] { return stopped_ || !live_.empty() || !background_.empty(); });
    if (stopped_) return;
    auto batch = TakeBatch(lock);
    if (batch.empty()) continue;
    lock.unlock();
    Run(std::move(batch));
    lock.lock();
  }
}

std::vector<std::shared_ptr<BatchJob>> Batcher::TakeBatch(std::unique_lock<std::mutex>& lock) {
  using Clock = BatchJob::Clock;
  const size_t max = static_cast<size_t>(options_.max_batch_size);
  if (options_.max_queue_delay_us > 0) {
    // Wait for the batch to fill, at most until the oldest frame has waited the delay.
    const auto& oldest = !live_.empty() ? live_.front() : background_.front();
    const auto until = oldest->enqueued + std::chrono::microseconds(options_.max_queue_delay_us);
    cv_.wait_until(lock, until, [&] { return stopped_ || live_.size() + background_.size() >= max; });
    if (stopped_ || (live_.empty() && background_.empty())) return {};
  }
  std::vector<std::shared_ptr<BatchJob>> batch, dropped;
  std::shared_ptr<const LoadedModel> model;
  const auto now = Clock::now();
  for (auto* q : {&live_, &background_}) {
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

void Batcher::Run(std::vector<std::shared_ptr<BatchJob>> batch) {
  using Clock = BatchJob::Clock;
  const auto start = Clock::now();
  std::vector<torch::Tensor> inputs;
  inputs.reserve(batch.size());
  for (auto& j : batch) inputs.push_back(j->input);
  StatusOr<torch::Tensor> disp = InternalError("not run");
  try {
    torch::Tensor input = inputs.size() == 1 ? inputs[0] : torch::cat(inputs, 0);
    disp = batch.front()->model->estimator->model().Predict(input);
  } catch (const c10::Error& e) {
    disp = InternalError(std::string("batching failed: ") + e.what_without_backtrace());
  }
  const double inference_seconds = SecondsBetween(start, Clock::now());
  const int n = static_cast<int>(batch.size());
  if (metrics_) metrics_->BatchRan(n, inference_seconds);
  if (!disp.ok()) spdlog::error("forward pass over {} frame(s) failed: {}", n, disp.status().ToString());
  for (int i = 0; i < n; ++i) {
    auto& j = batch[i];
    const double queue_seconds = SecondsBetween(j->enqueued, start);
    if (metrics_) metrics_->QueueWait(queue_seconds);
    if (!disp.ok()) {
      j->result.set_value(disp.status());
      continue;
    }
    BatchOutput out;
    out.disparity = (*disp)[i].to(torch::kCPU);
    out.queue_seconds = queue_seconds;
    out.inference_seconds = inference_seconds;
    out.batch_size = n;
    j->result.set_value(std::move(out));
  }
}

}  // namespace scat::serve
