// DataLoader: builds batches on worker threads ahead of the training loop.
//
// An epoch's order is a permutation drawn from (seed, epoch) (or the identity without
// shuffling); batch k holds samples order[k·B .. k·B+B). Workers claim batch numbers in order
// and build them in parallel (each sample through MonoDataset::Get, so augmentation depends
// only on (seed, epoch, index)); Next() hands them out strictly in batch order. At most
// `prefetch_batches` batches are built ahead of the consumer, which bounds memory. Starting an
// epoch at batch k (a resume) gives exactly the batches k, k+1, ... of the uninterrupted run.
//
// Next() reports how long it waited, which the trainer logs as data-wait time.
//
// Thread-safety: one consumer thread calls StartEpoch/Next; workers are internal.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "core/util/status.h"
#include "trainer/data/dataset.h"

namespace scat::train {

struct LoaderOptions {
  // Samples per batch. Default: 12 (Monodepth2).
  int batch_size = 12;
  // Worker threads building batches. Default: 2.
  int num_workers = 2;
  // Batches built ahead of the consumer. Default: 4.
  int prefetch_batches = 4;
  // Shuffle each epoch. Default: true.
  bool shuffle = true;
  // Drop the last incomplete batch of an epoch. Default: true (Monodepth2).
  bool drop_last = true;
  // Seed of the shuffles. Default: 0.
  uint64_t seed = 0;
  // Data-parallel training: batch_size is the global batch and this loader builds only
  // rank's slice of each (samples [rank·b, rank·b + b) of it, b = batch_size / world_size;
  // the last rank also takes any remainder). Every rank draws the same epoch order, so an
  // epoch visits each sample once over all ranks. Default: rank 0 of 1 (the whole batch).
  int rank = 0;
  int world_size = 1;
};

class DataLoader {
 public:
  DataLoader(std::shared_ptr<const MonoDataset> dataset, LoaderOptions options);
  ~DataLoader();
  DataLoader(const DataLoader&) = delete;
  DataLoader& operator=(const DataLoader&) = delete;

  // Batches per epoch.
  int64_t batches_per_epoch() const;
  // Stops the current epoch's workers and starts `epoch` at batch `first_batch`.
  void StartEpoch(int64_t epoch, int64_t first_batch = 0);
  // The next batch of the epoch, nullopt at its end; a sample's load error ends it with that
  // error. `wait_seconds` (optional) receives the time spent blocked.
  std::optional<StatusOr<Batch>> Next(double* wait_seconds = nullptr);

  // The epoch's sample order (exposed for tests).
  std::vector<int64_t> EpochOrder(int64_t epoch) const;

 private:
  void Stop();
  void Work();

  std::shared_ptr<const MonoDataset> dataset_;
  LoaderOptions options_;

  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  int64_t epoch_ = 0;
  std::vector<int64_t> order_;
  int64_t next_claim_ = 0;    // next batch number a worker takes
  int64_t next_consume_ = 0;  // next batch number Next() returns
  std::map<int64_t, StatusOr<Batch>> ready_;
  std::vector<std::thread> workers_;
};

}  // namespace scat::train
