// scat-init-model: a freshly initialised (untrained) model checkpoint, for tests, demos and
// as the starting point of training.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include "core/checkpoint/model_checkpoint.h"
#include "core/util/allocator.h"

using namespace scat;

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  CLI::App app{"scat-init-model: write an untrained scatdepth checkpoint"};
  std::string output, kappa_form = "constant";
  Architecture arch;
  bool pose = false;
  uint64_t seed = 0;
  app.add_option("--output", output, "checkpoint to write (.ckpt)")->required();
  app.add_option("--layers", arch.num_layers, "ResNet depth: 18, 34 or 50")->capture_default_str();
  app.add_option("--kappa", arch.kappa, "skip scale κ in (0, 1]")->capture_default_str();
  app.add_option("--kappa-form", kappa_form, "constant or per_level")->capture_default_str();
  app.add_option("--width", arch.width, "input width (multiple of 32)")->capture_default_str();
  app.add_option("--height", arch.height, "input height (multiple of 32)")->capture_default_str();
  app.add_option("--min-depth", arch.min_depth, "metres")->capture_default_str();
  app.add_option("--max-depth", arch.max_depth, "metres")->capture_default_str();
  app.add_flag("--pose", pose, "include a PoseNet");
  app.add_option("--seed", seed, "initialisation seed")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  auto form = ParseKappaForm(kappa_form);
  if (!form.ok()) { spdlog::error("{}", form.status().ToString()); return 2; }
  arch.kappa_form = *form;
  if (Status s = arch.Validate(); !s.ok()) { spdlog::error("{}", s.ToString()); return 2; }
  torch::manual_seed(seed);
  DepthNet depth(arch);
  PoseNet pose_net = pose ? PoseNet(18) : PoseNet(nullptr);
  CheckpointMetadata meta;
  meta.architecture = arch;
  meta.training_mode = "init";
  meta.hyperparameters = {{"seed", seed}};
  if (Status s = SaveModel(output, meta, depth, pose_net); !s.ok()) {
    spdlog::error("{}", s.ToString());
    return 1;
  }
  spdlog::info("wrote {} (ResNet-{}, {}x{}, kappa {} {})", output, arch.num_layers, arch.width, arch.height,
               arch.kappa, kappa_form);
  return 0;
}
