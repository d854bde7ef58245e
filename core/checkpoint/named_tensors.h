// Ordered (name, tensor) pairs: a state dict in file order.
#pragma once

#include <torch/types.h>

#include <string>
#include <utility>
#include <vector>

namespace scat {

using NamedTensors = std::vector<std::pair<std::string, torch::Tensor>>;

}  // namespace scat
