// Data-parallel training on LibTorch's c10d: the process group of one training run and the
// collectives the trainer and its modes need. Gloo on the CPU (Debian's libgloo-dev, the
// library LibTorch was built with); the transport and the all-reduce are Gloo's.
//
// Ranks are started like torchrun's: RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT in the
// environment (scat-train --nproc N starts N local ranks with them). Rank 0 hosts the c10d
// TCPStore the ranks meet at. Every rank runs the same configuration: train.batch_size is the
// global batch, and each rank builds and trains on its own slice of it (the loader's
// LoaderOptions::rank), so an epoch visits each sample once over all ranks, and averaging the
// gradients over ranks gives one process's gradient of the global batch.
//
// Errors: a peer that is gone (killed, crashed) or a collective that does not complete within
// dist.timeout_seconds is UNAVAILABLE naming the collective; Gloo's own message is kept.
//
// Thread-safety: one training thread per process uses its Collective.
#pragma once

#include <torch/torch.h>

#include <chrono>
#include <cstdint>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "core/util/status.h"

namespace c10d {
class ProcessGroup;
class Store;
class Work;
}  // namespace c10d

namespace scat::train {

struct DistributedOptions {
  // This process's rank, 0 .. world_size - 1. Default: 0.
  int rank = 0;
  // Processes in the run; 1 = not distributed. Default: 1.
  int world_size = 1;
  // Where rank 0's store listens. Default: 127.0.0.1:29500 (torchrun's port).
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  // How long a rank waits for its peers to meet and for each collective. Default: 600 s.
  std::chrono::seconds timeout{600};
  // Gradients are averaged in flat buckets of about this many bytes. Default: 25 MiB
  // (PyTorch DDP's bucket_cap_mb).
  int64_t bucket_bytes = 25 << 20;
};

// torchrun's variables: WORLD_SIZE unset = {0, 1}; otherwise RANK, MASTER_ADDR (default
// 127.0.0.1) and MASTER_PORT (default 29500) with it. INVALID_ARGUMENT naming a variable that
// is not a number in range.
StatusOr<DistributedOptions> DistributedOptionsFromEnv();

class GradientAverager;

class Collective {
 public:
  // Meets the other ranks (rank 0 starts the store). UNAVAILABLE when they do not all come
  // within options.timeout; INVALID_ARGUMENT for world_size < 2 or a rank outside it.
  static StatusOr<std::unique_ptr<Collective>> Connect(const DistributedOptions& options);
  ~Collective();

  int rank() const { return options_.rank; }
  int world_size() const { return options_.world_size; }

  // Replaces each tensor by its mean over the ranks, in place. Every rank must pass the same
  // shapes in the same order. Tensors are packed into flat float buckets of about
  // bucket_bytes, one all-reduce each.
  Status Average(const std::vector<torch::Tensor>& tensors);
  // Average() of the defined gradients of `params` (every rank must have the same ones
  // defined, which the same step on every rank gives).
  Status AverageGradients(const std::vector<torch::Tensor>& params);
  // The mean of a scalar over the ranks (a loss, for the log and the finite check).
  StatusOr<double> Mean(double value);
  // True on every rank when it is true on any (a stop request, a time limit).
  StatusOr<bool> Any(bool value);
  // The same for several flags in one all-reduce (element by element).
  StatusOr<std::vector<bool>> Any(const std::vector<bool>& values);
  // Rank 0's values copied into `tensors` on every rank, in place (one message for all).
  Status Broadcast(const std::vector<torch::Tensor>& tensors);
  // Whether `tensors` hold the same values on every rank (their sum and sum of squares
  // compared over the ranks; a cheap check that the replicas did not drift).
  StatusOr<bool> Identical(const std::vector<torch::Tensor>& tensors);

 private:
  friend class GradientAverager;
  Collective(DistributedOptions options, c10::intrusive_ptr<c10d::Store> store,
             c10::intrusive_ptr<c10d::ProcessGroup> group);
  // Starts an all-reduce of `tensors` in place (throws what c10d throws); AllReduce waits for it.
  c10::intrusive_ptr<c10d::Work> StartAllReduce(std::vector<at::Tensor>& tensors, int op);
  // UNAVAILABLE naming the collective, the ranks and c10d's message.
  Status Failure(const char* what, const std::exception& e) const;
  Status AllReduce(std::vector<at::Tensor>& tensors, int op, const char* what);

  DistributedOptions options_;
  c10::intrusive_ptr<c10d::Store> store_;
  c10::intrusive_ptr<c10d::ProcessGroup> group_;
};

// AverageGradients() overlapped with backward(), as PyTorch's DDP does it: hooks on the
// parameters launch a bucket's all-reduce (asynchronously, on Gloo's thread) as soon as every
// gradient in it has been computed, so the transfer of the last layers' gradients runs while
// backward() is still computing the first layers'. Buckets of about bucket_bytes are made in
// reverse parameter order (the order backward() produces gradients). Make one before
// backward() and call Finish() after it: it waits for the launched all-reduces, reduces the
// buckets that did not fill (parameters that got no gradient this step), and writes the
// means into .grad(). The result is bit-equal to AverageGradients() (the same element-wise
// sums over the ranks). For one backward() per object; the hooks go with the object.
class GradientAverager {
 public:
  GradientAverager(Collective* collective, const std::vector<torch::Tensor>& params);
  ~GradientAverager();
  GradientAverager(const GradientAverager&) = delete;
  GradientAverager& operator=(const GradientAverager&) = delete;

  // UNAVAILABLE as AverageGradients() when a collective fails; FAILED_PRECONDITION when called twice.
  Status Finish();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace scat::train
