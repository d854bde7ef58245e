#include "core/checkpoint/monodepth2_import.h"

#include <filesystem>

#include "core/checkpoint/model_checkpoint.h"
#include "core/checkpoint/torch_save.h"
#include "core/io/file.h"

namespace scat {

namespace {
bool StartsWith(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }

// Adds file tensors as prefix + key; drops encoder.fc.*.
Status AddWithPrefix(const std::string& path, const std::string& prefix, Checkpoint& ckpt, TorchSaveFile* keep) {
  auto f = ReadTorchSave(path);
  if (!f.ok()) return f.status();
  for (auto& [k, t] : f->tensors) {
    if (StartsWith(k, "encoder.fc.")) continue;
    ckpt.tensors.emplace_back(prefix + k, t);
  }
  if (keep) *keep = std::move(*f);
  return Status::Ok();
}

int InferLayers(const Checkpoint& c) {
  bool bottleneck = false, deep = false;
  for (const auto& [k, t] : c.tensors) {
    if (StartsWith(k, "depth.encoder.encoder.layer1.0.conv3.")) bottleneck = true;
    if (StartsWith(k, "depth.encoder.encoder.layer3.5.")) deep = true;
  }
  return bottleneck ? 50 : (deep ? 34 : 18);
}
}  // namespace

StatusOr<Checkpoint> ImportMonodepth2(const Monodepth2Files& files) {
  if (files.encoder.empty() || files.depth.empty())
    return InvalidArgumentError("Monodepth2 import needs both the encoder and the depth file");
  if (files.pose_encoder.empty() != files.pose.empty())
    return InvalidArgumentError("give both pose files (pose_encoder and pose) or neither");
  Checkpoint ckpt;
  TorchSaveFile encoder;
  RETURN_IF_ERROR(AddWithPrefix(files.encoder, "depth.encoder.", ckpt, &encoder));
  RETURN_IF_ERROR(AddWithPrefix(files.depth, "depth.decoder.", ckpt, nullptr));
  const bool has_pose = !files.pose.empty();
  if (has_pose) {
    RETURN_IF_ERROR(AddWithPrefix(files.pose_encoder, "pose.encoder.", ckpt, nullptr));
    RETURN_IF_ERROR(AddWithPrefix(files.pose, "pose.decoder.", ckpt, nullptr));
  }
  CheckpointMetadata& m = ckpt.metadata;
  m.architecture.num_layers = InferLayers(ckpt);
  m.architecture.kappa = 1.0;
  if (encoder.scalars.count("height")) m.architecture.height = static_cast<int>(encoder.scalars["height"]);
  if (encoder.scalars.count("width")) m.architecture.width = static_cast<int>(encoder.scalars["width"]);
  m.has_pose = has_pose;
  m.training_mode = "imported";
  m.data = {{"imported_from", "monodepth2"}, {"encoder", files.encoder}, {"depth", files.depth}};
  if (has_pose) {
    m.data["pose_encoder"] = files.pose_encoder;
    m.data["pose"] = files.pose;
  }
  if (encoder.scalars.count("use_stereo") && encoder.scalars["use_stereo"] != 0) m.depth_scale = 5.4;
  RETURN_IF_ERROR(m.architecture.Validate());
  // Prove the tensors fit the declared networks before anyone writes a file.
  auto bundle = ModelFromCheckpoint(ckpt, torch::kCPU);
  if (!bundle.ok()) return bundle.status().WithContext("Monodepth2 import");
  return ckpt;
}

Status ExportMonodepth2(const Checkpoint& ckpt, const std::string& dir) {
  const Architecture& a = ckpt.metadata.architecture;
  if (a.kappa != 1.0)
    return FailedPreconditionError("a model with kappa " + std::to_string(a.kappa) +
                                   " has no Monodepth2 equivalent (its decoder has no skip scaling)");
  RETURN_IF_ERROR(MakeDirs(dir));
  struct Out {
    std::string prefix, file;
    TorchSaveFile f;
  };
  std::vector<Out> outs = {{"depth.encoder.", "encoder.pth", {}}, {"depth.decoder.", "depth.pth", {}}};
  if (ckpt.metadata.has_pose) {
    outs.push_back({"pose.encoder.", "pose_encoder.pth", {}});
    outs.push_back({"pose.decoder.", "pose.pth", {}});
  }
  for (auto& o : outs)
    for (const auto& [k, t] : ckpt.tensors)
      if (StartsWith(k, o.prefix)) o.f.tensors.emplace_back(k.substr(o.prefix.size()), t);
  const int c4 = a.num_layers > 34 ? 2048 : 512;
  for (size_t i = 0; i < outs.size(); i += 2) {  // encoders: 0 and 2
    outs[i].f.tensors.emplace_back("encoder.fc.weight", torch::zeros({1000, i == 0 ? c4 : 512}));
    outs[i].f.tensors.emplace_back("encoder.fc.bias", torch::zeros({1000}));
  }
  outs[0].f.scalars = {{"height", a.height}, {"width", a.width}, {"use_stereo", 0}};
  for (const auto& o : outs)
    RETURN_IF_ERROR(WriteTorchSave((std::filesystem::path(dir) / o.file).string(), o.f));
  return Status::Ok();
}

}  // namespace scat
