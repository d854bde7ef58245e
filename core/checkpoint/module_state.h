// Moving a module's parameters and buffers to and from named tensors, strictly.
#pragma once

#include <torch/nn/module.h>

#include <string>

#include "core/checkpoint/named_tensors.h"
#include "core/util/status.h"

namespace scat {

// Parameters then buffers, recursive, each name prefixed with `prefix` (e.g. "depth.").
NamedTensors CollectState(const torch::nn::Module& module, const std::string& prefix);

// Copies every tensor named `prefix<name>` into the module. Strict: a parameter or buffer
// with no tensor, a tensor with no parameter, or a shape mismatch is FAILED_PRECONDITION
// ("weights do not fit the declared architecture: ..."); a non-finite floating value is
// FAILED_PRECONDITION too. Tensors with other prefixes are ignored. Nothing is copied unless
// every check passes.
Status LoadState(torch::nn::Module& module, const NamedTensors& tensors, const std::string& prefix);

}  // namespace scat
