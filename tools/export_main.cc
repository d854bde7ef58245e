// scat-export: a serving checkpoint from a training one.
//
//   scat-export --model IN.ckpt --output OUT.ckpt [--fp16] [--no-pose] [--depth-scale X]
//
// Drops the trainer's state ("train." tensors: optimiser moments, RNG), optionally the pose
// network (serving needs only depth), and optionally stores the floating-point weights as
// float16 (they load into float32 networks; about half the size). Metadata (architecture,
// training mode and hyper-parameters, data, stored evaluations) is kept; the export itself is
// recorded under training.hyperparameters.export. The output is written atomically.
// Exit 0 on success, 2 for bad arguments or an unreadable/unusable input.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include "core/checkpoint/checkpoint.h"
#include "core/checkpoint/model_checkpoint.h"
#include "core/util/allocator.h"

using namespace scat;

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  CLI::App app{"scat-export: a serving checkpoint (no trainer state, optional fp16, optional no pose)"};
  std::string input, output;
  bool fp16 = false, no_pose = false;
  double depth_scale = 0;
  app.add_option("--model", input, "input checkpoint (.ckpt)")->required();
  app.add_option("--output", output, "output checkpoint (.ckpt)")->required();
  app.add_flag("--fp16", fp16, "store floating-point weights as float16");
  app.add_flag("--no-pose", no_pose, "leave the pose network out");
  app.add_option("--depth-scale", depth_scale, "metres per unit of predicted depth to record (0 = keep)");
  CLI11_PARSE(app, argc, argv);

  auto ckpt = ReadCheckpoint(input);
  if (!ckpt.ok()) {
    spdlog::error("{}: {}", input, ckpt.status().ToString());
    return 2;
  }
  Checkpoint out;
  out.metadata = ckpt->metadata;
  out.metadata.created_at.clear();
  out.metadata.weights_sha256.clear();
  size_t dropped = 0;
  for (auto& [name, t] : ckpt->tensors) {
    const bool train = name.rfind("train.", 0) == 0;
    const bool pose = name.rfind("pose.", 0) == 0;
    if (train || (pose && no_pose)) {
      ++dropped;
      continue;
    }
    out.tensors.emplace_back(name, fp16 && t.is_floating_point() ? t.to(torch::kFloat16) : t);
  }
  if (no_pose) out.metadata.has_pose = false;
  if (depth_scale > 0) out.metadata.depth_scale = depth_scale;
  out.metadata.hyperparameters["export"] = {{"from_sha256", ckpt->metadata.weights_sha256},
                                            {"fp16", fp16},
                                            {"pose", !no_pose && ckpt->metadata.has_pose}};
  // The result must load as a model before it is written.
  if (auto b = ModelFromCheckpoint(out, torch::kCPU); !b.ok()) {
    spdlog::error("the exported model does not load: {}", b.status().ToString());
    return 2;
  }
  if (Status s = WriteCheckpoint(output, out); !s.ok()) {
    spdlog::error("{}: {}", output, s.ToString());
    return 2;
  }
  spdlog::info("wrote {} ({} tensors, {} dropped{})", output, out.tensors.size(), dropped, fp16 ? ", float16" : "");
  return 0;
}
