#include "core/util/threads.h"

#include <torch/torch.h>

#include <cstdlib>
#include <thread>

namespace scat {

int ConfigureTorchThreads(int requested) {
  int n = requested;
  if (n <= 0) {
    const char* env = std::getenv("OMP_NUM_THREADS");
    n = env != nullptr ? std::atoi(env) : 0;
  }
  if (n <= 0) n = static_cast<int>(std::thread::hardware_concurrency());
  if (n <= 0) n = 1;
  torch::set_num_threads(n);
  return torch::get_num_threads();
}

}  // namespace scat
