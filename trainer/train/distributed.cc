// The c10d process group of a training run; see distributed.h.
#include "trainer/train/distributed.h"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <cerrno>
#include <cstdlib>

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

Status Collective::AllReduce(std::vector<at::Tensor>& tensors, int op, const char* what) {
  try {
    c10d::AllreduceOptions ao;
    ao.reduceOp = c10d::ReduceOp(static_cast<c10d::ReduceOp::RedOpType>(op));
    ao.timeout = options_.timeout;
    group_->allreduce(tensors, ao)->wait();
    return Status::Ok();
  } catch (const std::exception& e) {
    return UnavailableError(std::string(what) + " across " + std::to_string(options_.world_size) +
                            " ranks failed on rank " + std::to_string(options_.rank) +
                            " (a peer stopped or timed out): " + e.what());
  }
}

Status Collective::Average(const std::vector<torch::Tensor>& tensors) {
  torch::NoGradGuard no_grad;
  size_t i = 0;
  while (i < tensors.size()) {
    // One bucket: consecutive tensors up to bucket_bytes (at least one).
    size_t j = i;
    int64_t bytes = 0;
    while (j < tensors.size() && (j == i || bytes + tensors[j].numel() * 4 <= options_.bucket_bytes)) {
      bytes += tensors[j].numel() * 4;
      ++j;
    }
    std::vector<at::Tensor> bucket = {Pack(tensors, i, j, torch::kFloat)};
    RETURN_IF_ERROR(AllReduce(bucket, c10d::ReduceOp::SUM, "gradient all-reduce"));
    bucket[0].div_(static_cast<double>(options_.world_size));
    Unpack(bucket[0], tensors, i, j);
    i = j;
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

}  // namespace scat::train
