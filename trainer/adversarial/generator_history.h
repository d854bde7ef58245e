// The history buffer of CGS (REFERENCE §1): frozen snapshots of past generators. Push()
// copies the current generator's parameters; when the buffer is full the oldest snapshot goes
// (FIFO). Sample(j) draws j distinct snapshots (all of them when fewer) from LibTorch's
// default generator, so a resumed run draws as the uninterrupted one does.
//
// Checkpoint state: "<prefix>count" and "<prefix><k>.<parameter>" for k = 0 (oldest) ...
//
// Thread-safety: one training thread.
#pragma once

#include <deque>
#include <string>
#include <vector>

#include "core/checkpoint/named_tensors.h"
#include "core/util/status.h"
#include "trainer/adversarial/noise_generator.h"

namespace scat::adversarial {

class GeneratorHistory {
 public:
  // capacity ≥ 1 (smaller values are raised to 1).
  explicit GeneratorHistory(int capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  void Push(const NoiseGenerator& current);
  size_t size() const { return snapshots_.size(); }
  int capacity() const { return capacity_; }
  // Snapshot i's parameters (detached copies, parameters() order); i < size().
  const std::vector<torch::Tensor>& at(size_t i) const { return snapshots_.at(i); }
  // δ of snapshot i for noise z (and image x when image-conditioned), without gradient.
  torch::Tensor Apply(size_t i, const NoiseGenerator& like, const torch::Tensor& z, const torch::Tensor& x) const;

  // Indices of min(j, size()) distinct snapshots, drawn uniformly.
  std::vector<size_t> Sample(int j) const;

  void Collect(const std::string& prefix, const NoiseGenerator& like, NamedTensors* out) const;
  // Rebuilds the buffer from Collect's tensors, named and shaped like `like`'s parameters.
  // FAILED_PRECONDITION for a missing or ill-shaped snapshot tensor; an absent count is an
  // empty buffer.
  Status Load(const std::string& prefix, const NamedTensors& in, const NoiseGenerator& like);

 private:
  int capacity_;
  std::deque<std::vector<torch::Tensor>> snapshots_;
};

}  // namespace scat::adversarial
