#include "trainer/train/optimizer_state.h"

#include <torch/torch.h>

#include <map>

namespace scat::train {
namespace {
std::string Key(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }
}  // namespace

void CollectAdamState(const torch::optim::Adam& adam, const std::string& prefix, NamedTensors* out) {
  const auto& groups = adam.param_groups();
  for (size_t g = 0; g < groups.size(); ++g) {
    const std::string gp = prefix + "." + std::to_string(g) + ".";
    out->emplace_back(gp + "lr", torch::tensor(static_cast<const torch::optim::AdamOptions&>(groups[g].options()).lr(),
                                               torch::kDouble));
    const auto& params = groups[g].params();
    for (size_t i = 0; i < params.size(); ++i) {
      auto it = adam.state().find(Key(params[i]));
      if (it == adam.state().end()) continue;
      const auto& s = static_cast<const torch::optim::AdamParamState&>(*it->second);
      const std::string p = gp + std::to_string(i) + ".";
      out->emplace_back(p + "step", torch::tensor(s.step(), torch::kLong));
      out->emplace_back(p + "exp_avg", s.exp_avg().detach().cpu().clone());
      out->emplace_back(p + "exp_avg_sq", s.exp_avg_sq().detach().cpu().clone());
      if (s.max_exp_avg_sq().defined()) out->emplace_back(p + "max_exp_avg_sq", s.max_exp_avg_sq().detach().cpu().clone());
    }
  }
}

Status LoadAdamState(torch::optim::Adam* adam, const std::string& prefix, const NamedTensors& in) {
  std::map<std::string, torch::Tensor> by_name(in.begin(), in.end());
  auto& groups = adam->param_groups();
  for (size_t g = 0; g < groups.size(); ++g) {
    const std::string gp = prefix + "." + std::to_string(g) + ".";
    if (auto lr = by_name.find(gp + "lr"); lr != by_name.end()) {
      static_cast<torch::optim::AdamOptions&>(groups[g].options()).lr(lr->second.item<double>());
    }
    auto& params = groups[g].params();
    for (size_t i = 0; i < params.size(); ++i) {
      const std::string p = gp + std::to_string(i) + ".";
      auto step = by_name.find(p + "step");
      if (step == by_name.end()) continue;
      auto m = by_name.find(p + "exp_avg");
      auto v = by_name.find(p + "exp_avg_sq");
      if (m == by_name.end() || v == by_name.end()) {
        return FailedPreconditionError("optimiser state '" + p + "' is incomplete");
      }
      if (m->second.sizes() != params[i].sizes() || v->second.sizes() != params[i].sizes()) {
        return FailedPreconditionError("optimiser state '" + p + "' does not fit its parameter");
      }
      auto s = std::make_unique<torch::optim::AdamParamState>();
      s->step(step->second.item<int64_t>());
      s->exp_avg(m->second.to(params[i].device()).clone());
      s->exp_avg_sq(v->second.to(params[i].device()).clone());
      if (auto mx = by_name.find(p + "max_exp_avg_sq"); mx != by_name.end()) {
        s->max_exp_avg_sq(mx->second.to(params[i].device()).clone());
      }
      adam->state()[Key(params[i])] = std::move(s);
    }
  }
  return Status::Ok();
}

void SetLearningRate(torch::optim::Optimizer* optimizer, double lr) {
  for (auto& g : optimizer->param_groups()) g.options().set_lr(lr);
}

void CollectAdamAndSteps(const torch::optim::Adam& adam, const std::string& step_name, int64_t steps,
                         NamedTensors* out) {
  CollectAdamState(adam, "adam", out);
  out->emplace_back(step_name, torch::tensor(steps, torch::kLong));
}

Status LoadAdamAndSteps(torch::optim::Adam* adam, const std::string& step_name, const NamedTensors& in,
                        int64_t* steps) {
  RETURN_IF_ERROR(LoadAdamState(adam, "adam", in));
  *steps = 0;
  for (const auto& [n, t] : in) {
    if (n == step_name) *steps = t.item<int64_t>();
  }
  return Status::Ok();
}

}  // namespace scat::train
