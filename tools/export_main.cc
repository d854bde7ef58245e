// scat-export: a serving checkpoint from a training one.
//
//   scat-export --model IN.ckpt --output OUT.ckpt [--fp16] [--no-pose] [--depth-scale X]
//               [--average B.ckpt --average C.ckpt ...]
//
// Drops the trainer's state ("train." tensors: optimiser moments, RNG), optionally the pose
// network (serving needs only depth), and optionally stores the floating-point weights as
// float16 (they load into float32 networks; about half the size). Metadata (architecture,
// training mode and hyper-parameters, data, stored evaluations) is kept; the export itself is
// recorded under training.hyperparameters.export. With --average the weights are the uniform
// average of IN and the other checkpoints (a "model soup" of runs fine-tuned from one start:
// every floating-point tensor the mean over the inputs, integer ones such as batch norm's
// counters IN's); the inputs must hold the same tensors with the same shapes. The output is
// written atomically.
// Exit 0 on success, 2 for bad arguments or an unreadable/unusable input.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <map>
#include <nlohmann/json.hpp>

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
  std::vector<std::string> average;
  app.add_option("--average", average, "also average the weights of this checkpoint (repeatable): a uniform model soup");
  CLI11_PARSE(app, argc, argv);

  auto ckpt = ReadCheckpoint(input);
  if (!ckpt.ok()) {
    spdlog::error("{}: {}", input, ckpt.status().ToString());
    return 2;
  }
  nlohmann::json averaged = nlohmann::json::array();
  if (!average.empty()) {
    std::map<std::string, torch::Tensor> sum;
    for (auto& [name, t] : ckpt->tensors)
      if (t.is_floating_point()) sum[name] = t.to(torch::kDouble);
    for (const std::string& other : average) {
      auto o = ReadCheckpoint(other);
      if (!o.ok()) {
        spdlog::error("{}: {}", other, o.status().ToString());
        return 2;
      }
      size_t matched = 0;
      for (auto& [name, t] : o->tensors) {
        if (!t.is_floating_point()) continue;
        auto it = sum.find(name);
        if (it == sum.end() || it->second.sizes() != t.sizes()) {
          spdlog::error("{}: tensor '{}' is not in {} with the same shape; only runs of one architecture can be averaged",
                        other, name, input);
          return 2;
        }
        it->second += t.to(torch::kDouble);
        ++matched;
      }
      if (matched != sum.size()) {
        spdlog::error("{} holds {} floating-point tensors, {} holds {}", other, matched, input, sum.size());
        return 2;
      }
      averaged.push_back(o->metadata.weights_sha256);
    }
    const double n = 1.0 + static_cast<double>(average.size());
    for (auto& [name, t] : ckpt->tensors)
      if (t.is_floating_point()) t = (sum[name] / n).to(t.scalar_type());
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
  if (!averaged.empty()) out.metadata.hyperparameters["export"]["averaged_with_sha256"] = averaged;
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
