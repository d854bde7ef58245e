#include "core/checkpoint/module_state.h"

#include <torch/torch.h>

#include <map>

namespace scat {

NamedTensors CollectState(const torch::nn::Module& module, const std::string& prefix) {
  NamedTensors out;
  for (const auto& p : module.named_parameters(/*recurse=*/true)) out.emplace_back(prefix + p.key(), p.value());
  for (const auto& b : module.named_buffers(/*recurse=*/true)) out.emplace_back(prefix + b.key(), b.value());
  return out;
}

Status LoadState(torch::nn::Module& module, const NamedTensors& tensors, const std::string& prefix) {
  std::map<std::string, torch::Tensor> given;
  for (const auto& [name, t] : tensors)
    if (name.compare(0, prefix.size(), prefix) == 0) given[name.substr(prefix.size())] = t;

  std::map<std::string, torch::Tensor> targets;
  for (const auto& p : module.named_parameters(true)) targets[p.key()] = p.value();
  for (const auto& b : module.named_buffers(true)) targets[b.key()] = b.value();

  const std::string kMismatch = "weights do not fit the declared architecture: ";
  for (const auto& [name, target] : targets) {
    auto it = given.find(name);
    if (it == given.end()) return FailedPreconditionError(kMismatch + "missing tensor '" + prefix + name + "'");
    if (it->second.sizes() != target.sizes())
      return FailedPreconditionError(kMismatch + "'" + prefix + name + "' has shape " +
                                     c10::str(it->second.sizes()) + ", the network expects " +
                                     c10::str(target.sizes()));
    if (it->second.is_floating_point() && !torch::isfinite(it->second).all().item<bool>())
      return FailedPreconditionError("non-finite values in weight '" + prefix + name + "'");
  }
  for (const auto& [name, t] : given)
    if (!targets.count(name)) return FailedPreconditionError(kMismatch + "unexpected tensor '" + prefix + name + "'");

  torch::NoGradGuard no_grad;
  for (auto& [name, target] : targets) target.copy_(given[name]);
  return Status::Ok();
}

}  // namespace scat
