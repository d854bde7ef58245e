// The c10d process group of a training run; see distributed.h.
#include "trainer/train/distributed.h"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <cerrno>
#include <cstdlib>
#include <mutex>
#include <optional>

namespace scat::train {
namespace {

StatusOr<long> EnvNumber(const char* name, long fallback, long lo, long hi) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  errno = 0;
  const long n = std::strtol(v, &end, 10);
  if (errno != 0 || *end != '\0' || n < lo || n > hi)
    return InvalidArgumentError(std::string(name) + "='" + v + "' is not a number in " + std::to_string(lo) + ".." +
                                std::to_string(hi));
  return n;
}

// The tensors flattened into one vector of `dtype` (one collective for all), and back.
torch::Tensor Pack(const std::vector<torch::Tensor>& tensors, size_t begin, size_t end, torch::ScalarType dtype) {
  std::vector<torch::Tensor> flat;
  for (size_t k = begin; k < end; ++k) flat.push_back(tensors[k].detach().reshape({-1}).to(dtype));
  return torch::cat(flat);
}
void Unpack(const torch::Tensor& packed, const std::vector<torch::Tensor>& tensors, size_t begin, size_t end) {
  int64_t offset = 0;
  for (size_t k = begin; k < end; ++k) {
    const int64_t n = tensors[k].numel();
    tensors[k].detach().copy_(packed.narrow(0, offset, n).view(tensors[k].sizes()));
    offset += n;
  }
}

// Where each all-reduce bucket ends: consecutive tensors up to bucket_bytes as float32 (at
// least one per bucket); bucket b is [b == 0 ? 0 : ends[b - 1], ends[b]).
std::vector<size_t> BucketEnds(const std::vector<torch::Tensor>& tensors, int64_t bucket_bytes) {
  std::vector<size_t> ends;
  int64_t bytes = 0;
  for (size_t k = 0; k < tensors.size(); ++k) {
    const int64_t b = tensors[k].numel() * 4;
    if (k > 0 && bytes + b > bucket_bytes) {
      ends.push_back(k);
      bytes = 0;
    }
    bytes += b;
  }
  if (!tensors.empty()) ends.push_back(tensors.size());
  return ends;
}

}  // namespace

StatusOr<DistributedOptions> DistributedOptionsFromEnv() {
  DistributedOptions o;
  ASSIGN_OR_RETURN(const long world, EnvNumber("WORLD_SIZE", 1, 1, 1 << 16));
  o.world_size = static_cast<int>(world);
  if (o.world_size == 1) return o;
  ASSIGN_OR_RETURN(const long rank, EnvNumber("RANK", -1, 0, world - 1));
  if (rank < 0) return InvalidArgumentError("WORLD_SIZE is set but RANK is not");
  o.rank = static_cast<int>(rank);
  if (const char* addr = std::getenv("MASTER_ADDR"); addr != nullptr && *addr != '\0') o.master_addr = addr;
  ASSIGN_OR_RETURN(const long port, EnvNumber("MASTER_PORT", 29500, 1, 65535));
  o.master_port = static_cast<int>(port);
  return o;
}

Collective::Collective(DistributedOptions options, c10::intrusive_ptr<c10d::Store> store,
                       c10::intrusive_ptr<c10d::ProcessGroup> group)
    : options_(std::move(options)), store_(std::move(store)), group_(std::move(group)) {}

Collective::~Collective() = default;

StatusOr<std::unique_ptr<Collective>> Collective::Connect(const DistributedOptions& o) {
  if (o.world_size < 2) return InvalidArgumentError("a collective needs at least 2 ranks, not " + std::to_string(o.world_size));
  if (o.rank < 0 || o.rank >= o.world_size)
    return InvalidArgumentError("rank " + std::to_string(o.rank) + " is outside 0.." + std::to_string(o.world_size - 1));
  const std::string where = o.master_addr + ":" + std::to_string(o.master_port);
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<uint16_t>(o.master_port);
    so.isServer = o.rank == 0;
    so.numWorkers = static_cast<size_t>(o.world_size);
    so.waitWorkers = true;
    so.timeout = o.timeout;
    auto store = c10::make_intrusive<c10d::TCPStore>(o.master_addr, so);
    auto go = c10d::ProcessGroupGloo::Options::create(o.timeout);
    go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(o.master_addr));
    auto group = c10::make_intrusive<c10d::ProcessGroupGloo>(store, o.rank, o.world_size, go);
    return std::unique_ptr<Collective>(new Collective(o, store, group));
  } catch (const std::exception& e) {
    return UnavailableError("rank " + std::to_string(o.rank) + " of " + std::to_string(o.world_size) +
                            " could not meet the others at " + where + ": " + e.what());
  }
}

c10::intrusive_ptr<c10d::Work> Collective::StartAllReduce(std::vector<at::Tensor>& tensors, int op) {
  c10d::AllreduceOptions ao;
  ao.reduceOp = c10d::ReduceOp(static_cast<c10d::ReduceOp::RedOpType>(op));
  ao.timeout = options_.timeout;
  return group_->allreduce(tensors, ao);
}

Status Collective::Failure(const char* what, const std::exception& e) const {
  return UnavailableError(std::string(what) + " across " + std::to_string(options_.world_size) +
                          " ranks failed on rank " + std::to_string(options_.rank) +
                          " (a peer stopped or timed out): " + e.what());
}

Status Collective::AllReduce(std::vector<at::Tensor>& tensors, int op, const char* what) {
  try {
    StartAllReduce(tensors, op)->wait();
    return Status::Ok();
  } catch (const std::exception& e) {
    return Failure(what, e);
  }
}

Status Collective::Average(const std::vector<torch::Tensor>& tensors) {
  torch::NoGradGuard no_grad;
  size_t begin = 0;
  for (const size_t end : BucketEnds(tensors, options_.bucket_bytes)) {
    std::vector<at::Tensor> bucket = {Pack(tensors, begin, end, torch::kFloat)};
    RETURN_IF_ERROR(AllReduce(bucket, c10d::ReduceOp::SUM, "gradient all-reduce"));
    bucket[0].div_(static_cast<double>(options_.world_size));
    Unpack(bucket[0], tensors, begin, end);
    begin = end;
  }
  return Status::Ok();
}

Status Collective::AverageGradients(const std::vector<torch::Tensor>& params) {
  std::vector<torch::Tensor> grads;
  for (const auto& p : params)
    if (p.grad().defined()) grads.push_back(p.grad());
  return Average(grads);
}

StatusOr<double> Collective::Mean(double value) {
  std::vector<at::Tensor> t = {torch::full({1}, value, torch::kDouble)};
  RETURN_IF_ERROR(AllReduce(t, c10d::ReduceOp::SUM, "loss all-reduce"));
  return t[0].item<double>() / options_.world_size;
}

StatusOr<std::vector<bool>> Collective::Any(const std::vector<bool>& values) {
  std::vector<int> ints(values.begin(), values.end());
  std::vector<at::Tensor> t = {torch::tensor(ints, torch::kInt)};
  RETURN_IF_ERROR(AllReduce(t, c10d::ReduceOp::MAX, "flag all-reduce"));
  std::vector<bool> out;
  for (int64_t i = 0; i < t[0].numel(); ++i) out.push_back(t[0][i].item<int>() != 0);
  return out;
}

StatusOr<bool> Collective::Any(bool value) {
  ASSIGN_OR_RETURN(const std::vector<bool> any, Any(std::vector<bool>{value}));
  return any[0];
}

Status Collective::Broadcast(const std::vector<torch::Tensor>& tensors) {
  torch::NoGradGuard no_grad;
  if (tensors.empty()) return Status::Ok();
  // One message: every tensor packed into a float64 vector (exact for float32 values and
  // for integer counters below 2^53, such as batch norm's num_batches_tracked).
  std::vector<at::Tensor> packed = {Pack(tensors, 0, tensors.size(), torch::kDouble)};
  try {
    c10d::BroadcastOptions bo;
    bo.rootRank = 0;
    bo.timeout = options_.timeout;
    group_->broadcast(packed, bo)->wait();
  } catch (const std::exception& e) {
    return UnavailableError("broadcast from rank 0 failed on rank " + std::to_string(options_.rank) +
                            " (a peer stopped or timed out): " + e.what());
  }
  Unpack(packed[0], tensors, 0, tensors.size());
  return Status::Ok();
}

StatusOr<bool> Collective::Identical(const std::vector<torch::Tensor>& tensors) {
  torch::NoGradGuard no_grad;
  double sum = 0, squares = 0;
  for (const auto& t : tensors) {
    const auto d = t.detach().to(torch::kDouble);
    sum += d.sum().item<double>();
    squares += d.square().sum().item<double>();
  }
  std::vector<at::Tensor> hi = {torch::tensor({sum, squares}, torch::kDouble)};
  std::vector<at::Tensor> lo = {torch::tensor({-sum, -squares}, torch::kDouble)};
  RETURN_IF_ERROR(AllReduce(hi, c10d::ReduceOp::MAX, "replica check"));
  RETURN_IF_ERROR(AllReduce(lo, c10d::ReduceOp::MAX, "replica check"));
  return torch::equal(hi[0], -lo[0]);
}

struct GradientAverager::State {
  // One bucket's all-reduce, launched when its last gradient arrived (or by Finish()).
  struct Launched {
    std::vector<size_t> positions;  // the bucket's parameters that have a gradient
    at::Tensor flat;                // their gradients packed; summed in place by Gloo
    c10::intrusive_ptr<c10d::Work> work;
  };

  // Packs bucket b's gradients and starts its all-reduce without waiting. Caller holds mu.
  void Launch(size_t b) {
    Launched l;
    const size_t begin = b == 0 ? 0 : bucket_end[b - 1];
    std::vector<torch::Tensor> have;
    for (size_t k = begin; k < bucket_end[b]; ++k) {
      if (!grads[k].defined()) continue;
      l.positions.push_back(k);
      have.push_back(grads[k]);
    }
    if (!have.empty() && status.ok()) {
      try {
        torch::NoGradGuard no_grad;
        l.flat = Pack(have, 0, have.size(), torch::kFloat);
        std::vector<at::Tensor> one = {l.flat};
        l.work = collective->StartAllReduce(one, c10d::ReduceOp::SUM);
      } catch (const std::exception& e) {
        status = collective->Failure("gradient all-reduce", e);
      }
    }
    launched[b] = std::move(l);
  }

  Collective* collective;
  std::vector<torch::Tensor> params;  // in reverse order: the order backward() reaches them
  std::vector<torch::Tensor> grads;   // the gradient each hook saw, by position
  std::vector<size_t> bucket_end;     // bucket b holds positions [bucket_end[b - 1], bucket_end[b])
  std::vector<size_t> bucket_of;      // position -> bucket
  std::vector<size_t> waiting;        // per bucket: gradients not yet computed
  std::vector<std::optional<Launched>> launched;
  std::vector<unsigned> hooks;        // by position
  Status status;
  bool finished = false;
  std::mutex mu;  // hooks run on the thread that runs backward(); guarded all the same
};

GradientAverager::GradientAverager(Collective* collective, const std::vector<torch::Tensor>& params)
    : state_(std::make_unique<State>()) {
  State& st = *state_;
  st.collective = collective;
  for (auto it = params.rbegin(); it != params.rend(); ++it)
    if (it->requires_grad()) st.params.push_back(*it);
  const size_t n = st.params.size();
  st.grads.resize(n);
  st.bucket_end = BucketEnds(st.params, collective->options_.bucket_bytes);
  for (size_t b = 0, begin = 0; b < st.bucket_end.size(); begin = st.bucket_end[b++]) {
    st.waiting.push_back(st.bucket_end[b] - begin);
    for (size_t k = begin; k < st.bucket_end[b]; ++k) st.bucket_of.push_back(b);
  }
  st.launched.resize(st.bucket_end.size());
  State* s = state_.get();
  for (size_t k = 0; k < n; ++k) {
    st.hooks.push_back(st.params[k].register_hook([s, k](const torch::Tensor& grad) {
      std::lock_guard<std::mutex> lock(s->mu);
      if (s->finished || s->grads[k].defined()) return;
      s->grads[k] = grad;
      const size_t b = s->bucket_of[k];
      if (--s->waiting[b] == 0) s->Launch(b);
    }));
  }
}

GradientAverager::~GradientAverager() {
  for (size_t k = 0; k < state_->hooks.size(); ++k) state_->params[k].remove_hook(state_->hooks[k]);
}

Status GradientAverager::Finish() {
  State& st = *state_;
  std::lock_guard<std::mutex> lock(st.mu);
  if (st.finished) return FailedPreconditionError("GradientAverager::Finish() called twice");
  st.finished = true;
  // Buckets with a parameter that got no gradient: reduced now, in bucket order (the same on
  // every rank, as the same step leaves the same parameters without one).
  for (size_t b = 0; b < st.launched.size(); ++b)
    if (!st.launched[b]) st.Launch(b);
  torch::NoGradGuard no_grad;
  const double world = st.collective->world_size();
  for (auto& l : st.launched) {
    if (!l->work) continue;
    try {
      l->work->wait();
    } catch (const std::exception& e) {
      if (st.status.ok()) st.status = st.collective->Failure("gradient all-reduce", e);
      continue;
    }
    if (!st.status.ok()) continue;
    l->flat.div_(world);
    std::vector<torch::Tensor> targets;
    for (size_t k : l->positions) targets.push_back(st.params[k].grad());
    Unpack(l->flat, targets, 0, targets.size());
  }
  return st.status;
}

}  // namespace scat::train
