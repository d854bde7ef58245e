#include "trainer/adversarial/generator_history.h"

#include <torch/torch.h>

#include <map>

namespace scat::adversarial {

void GeneratorHistory::Push(const NoiseGenerator& current) {
  std::vector<torch::Tensor> copy;
  for (const auto& p : current->parameters()) copy.push_back(p.detach().clone());
  snapshots_.push_back(std::move(copy));
  while (static_cast<int>(snapshots_.size()) > capacity_) snapshots_.pop_front();
}

torch::Tensor GeneratorHistory::Apply(size_t i, const NoiseGenerator& like, const torch::Tensor& z, const torch::Tensor& x) const {
  torch::NoGradGuard no_grad;
  return ApplyGenerator(snapshots_.at(i), like->options().image_conditioned, z, x);
}

std::vector<size_t> GeneratorHistory::Sample(int j) const {
  std::vector<size_t> out;
  if (snapshots_.empty() || j <= 0) return out;
  auto perm = torch::randperm(static_cast<int64_t>(snapshots_.size()), torch::kLong);
  for (int64_t i = 0; i < std::min<int64_t>(j, perm.size(0)); ++i) out.push_back(static_cast<size_t>(perm[i].item<int64_t>()));
  return out;
}

void GeneratorHistory::Collect(const std::string& prefix, const NoiseGenerator& like, NamedTensors* out) const {
  out->emplace_back(prefix + "count", torch::tensor(static_cast<int64_t>(snapshots_.size()), torch::kLong));
  const auto names = like->named_parameters().keys();
  for (size_t k = 0; k < snapshots_.size(); ++k) {
    for (size_t i = 0; i < names.size() && i < snapshots_[k].size(); ++i) {
      out->emplace_back(prefix + std::to_string(k) + "." + names[i], snapshots_[k][i].cpu().clone());
    }
  }
}

Status GeneratorHistory::Load(const std::string& prefix, const NamedTensors& in, const NoiseGenerator& like) {
  std::map<std::string, torch::Tensor> by_name(in.begin(), in.end());
  int64_t count = 0;
  if (auto it = by_name.find(prefix + "count"); it != by_name.end()) count = it->second.item<int64_t>();
  const auto params = like->named_parameters();
  std::deque<std::vector<torch::Tensor>> loaded;
  for (int64_t k = 0; k < count; ++k) {
    std::vector<torch::Tensor> snapshot;
    for (const auto& p : params) {
      const std::string name = prefix + std::to_string(k) + "." + p.key();
      auto it = by_name.find(name);
      if (it == by_name.end()) return FailedPreconditionError("generator snapshot tensor '" + name + "' is missing");
      if (it->second.sizes() != p.value().sizes()) {
        return FailedPreconditionError("generator snapshot tensor '" + name + "' does not fit the generator");
      }
      snapshot.push_back(it->second.to(p.value().device(), p.value().scalar_type()).clone());
    }
    loaded.push_back(std::move(snapshot));
  }
  snapshots_ = std::move(loaded);
  return Status::Ok();
}

}  // namespace scat::adversarial
