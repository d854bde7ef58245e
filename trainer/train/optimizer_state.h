// Adam optimiser state ↔ named tensors, so that checkpoints carry it and a resumed run takes
// exactly the steps an uninterrupted one would.
//
// Names: `<prefix>.<group>.<index>.{exp_avg,exp_avg_sq,max_exp_avg_sq,step}` in parameter
// order, plus `<prefix>.<group>.lr` (float64 scalar).
//
// Thread-safety: not synchronised; call between steps.
#pragma once

#include <torch/optim/adam.h>

#include <string>

#include "core/checkpoint/named_tensors.h"
#include "core/util/status.h"

namespace scat::train {

void CollectAdamState(const torch::optim::Adam& adam, const std::string& prefix, NamedTensors* out);

// FAILED_PRECONDITION when a tensor is missing or its shape does not fit the parameter.
// Parameters without saved moments (an optimiser that had not stepped) are left fresh.
Status LoadAdamState(torch::optim::Adam* adam, const std::string& prefix, const NamedTensors& in);

// A mode's one optimiser and its step counter: CollectAdamState under "adam" plus
// `step_name` (an int64 scalar), and back. A checkpoint without `step_name` (written before
// the counter existed) loads with *steps = 0.
void CollectAdamAndSteps(const torch::optim::Adam& adam, const std::string& step_name, int64_t steps,
                         NamedTensors* out);
Status LoadAdamAndSteps(torch::optim::Adam* adam, const std::string& step_name, const NamedTensors& in,
                        int64_t* steps);

// Sets the learning rate of every parameter group.
void SetLearningRate(torch::optim::Optimizer* optimizer, double lr);

}  // namespace scat::train
