// scat-import-monodepth2: reference Monodepth2 weights (torch.save files) to one .ckpt.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "core/checkpoint/monodepth2_import.h"
#include "core/util/allocator.h"

using namespace scat;

int main(int argc, char** argv) {
  scat::ConfigureAllocator();
  CLI::App app{"scat-import-monodepth2: convert Monodepth2 weights to a scatdepth checkpoint"};
  Monodepth2Files f;
  std::string output;
  app.add_option("--encoder", f.encoder, "encoder.pth")->required();
  app.add_option("--depth", f.depth, "depth.pth")->required();
  app.add_option("--pose-encoder", f.pose_encoder, "pose_encoder.pth (optional, with --pose)");
  app.add_option("--pose", f.pose, "pose.pth (optional, with --pose-encoder)");
  app.add_option("--output", output, "checkpoint to write (.ckpt)")->required();
  CLI11_PARSE(app, argc, argv);
  auto ckpt = ImportMonodepth2(f);
  if (!ckpt.ok()) {
    spdlog::error("{}", ckpt.status().ToString());
    return 1;
  }
  if (Status s = WriteCheckpoint(output, *ckpt); !s.ok()) {
    spdlog::error("{}", s.ToString());
    return 1;
  }
  const auto& a = ckpt->metadata.architecture;
  spdlog::info("wrote {}: ResNet-{} {}x{}, {} tensors{}", output, a.num_layers, a.width, a.height,
               ckpt->tensors.size(), ckpt->metadata.has_pose ? ", with pose" : "");
  return 0;
}
