#include "trainer/data/loader.h"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <random>

#include "trainer/data/augment.h"

namespace scat::train {

DataLoader::DataLoader(std::shared_ptr<const MonoDataset> dataset, LoaderOptions options)
    : dataset_(std::move(dataset)), options_(options) {
  options_.batch_size = std::max(1, options_.batch_size);
  options_.num_workers = std::max(1, options_.num_workers);
  options_.prefetch_batches = std::max(1, options_.prefetch_batches);
  options_.world_size = std::max(1, options_.world_size);
  options_.rank = std::clamp(options_.rank, 0, options_.world_size - 1);
}

DataLoader::~DataLoader() { Stop(); }

int64_t DataLoader::batches_per_epoch() const {
  const int64_t n = static_cast<int64_t>(dataset_->size()), b = options_.batch_size;
  return options_.drop_last ? n / b : (n + b - 1) / b;
}

std::vector<int64_t> DataLoader::EpochOrder(int64_t epoch) const {
  std::vector<int64_t> order(dataset_->size());
  std::iota(order.begin(), order.end(), 0);
  if (options_.shuffle) {
    // A distinct stream from the per-sample augmentation draws (index −1).
    auto rng = SampleRng(options_.seed, epoch, -1);
    std::shuffle(order.begin(), order.end(), rng);
  }
  return order;
}

void DataLoader::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  for (auto& t : workers_) t.join();
  workers_.clear();
  ready_.clear();
}

void DataLoader::StartEpoch(int64_t epoch, int64_t first_batch) {
  Stop();
  std::lock_guard<std::mutex> lock(mu_);
  stop_ = false;
  epoch_ = epoch;
  order_ = EpochOrder(epoch);
  next_claim_ = next_consume_ = std::max<int64_t>(0, first_batch);
  for (int i = 0; i < options_.num_workers; ++i) workers_.emplace_back([this] { Work(); });
}

void DataLoader::Work() {
  const int64_t total = batches_per_epoch();
  for (;;) {
    int64_t k, epoch;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stop_ || next_claim_ >= total || next_claim_ < next_consume_ + options_.prefetch_batches; });
      if (stop_ || next_claim_ >= total) return;
      k = next_claim_++;
      epoch = epoch_;
    }
    // This rank's slice of global batch k (the whole batch in one process).
    const int64_t global_begin = k * options_.batch_size;
    const int64_t global_end = std::min<int64_t>(global_begin + options_.batch_size, static_cast<int64_t>(order_.size()));
    const int64_t slice = (global_end - global_begin) / options_.world_size;
    const int64_t begin = global_begin + options_.rank * slice;
    const int64_t end = options_.rank == options_.world_size - 1 ? global_end : begin + slice;
    std::vector<Sample> samples;
    StatusOr<Batch> batch = InvalidArgumentError("empty batch");
    Status error;
    for (int64_t i = begin; i < end && error.ok(); ++i) {
      auto s = dataset_->Get(static_cast<size_t>(order_[i]), epoch);
      if (!s.ok()) {
        error = Status(s.status().code(), dataset_->samples().samples[order_[i]].label + ": " + s.status().message());
      } else {
        samples.push_back(std::move(*s));
      }
    }
    batch = error.ok() ? Collate(samples) : StatusOr<Batch>(error);
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (stop_) return;
      ready_.emplace(k, std::move(batch));
    }
    cv_.notify_all();
  }
}

std::optional<StatusOr<Batch>> DataLoader::Next(double* wait_seconds) {
  const auto start = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mu_);
  std::optional<StatusOr<Batch>> out;
  if (next_consume_ < batches_per_epoch() && !workers_.empty()) {
    cv_.wait(lock, [&] { return ready_.count(next_consume_) > 0; });
    auto it = ready_.find(next_consume_);
    out.emplace(std::move(it->second));
    ready_.erase(it);
    ++next_consume_;
  }
  lock.unlock();
  cv_.notify_all();
  if (wait_seconds) {
    *wait_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return out;
}

}  // namespace scat::train
