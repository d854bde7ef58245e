// scat-inspect: verify a checkpoint and print its metadata as JSON.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/checkpoint/model_checkpoint.h"
#include "core/util/allocator.h"

using namespace scat;

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  CLI::App app{"scat-inspect: verify a .ckpt and print its metadata"};
  std::string path;
  bool tensors = false;
  app.add_option("checkpoint", path, "checkpoint (.ckpt)")->required();
  app.add_flag("--tensors", tensors, "also list tensor names and shapes");
  CLI11_PARSE(app, argc, argv);
  auto ckpt = ReadCheckpoint(path);
  if (!ckpt.ok()) {
    std::cerr << ckpt.status().ToString() << "\n";
    return 1;
  }
  auto model = ModelFromCheckpoint(*ckpt, torch::kCPU);
  if (!model.ok()) {
    std::cerr << model.status().ToString() << "\n";
    return 1;
  }
  nlohmann::json out = ckpt->metadata.ToJson();
  if (tensors) {
    out["tensors"] = nlohmann::json::object();
    for (const auto& [name, t] : ckpt->tensors) out["tensors"][name] = t.sizes().vec();
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}
