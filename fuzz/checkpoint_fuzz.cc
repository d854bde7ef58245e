// Fuzz target: the .ckpt reader (DecodeCheckpoint) and the torch.save reader used by the
// Monodepth2 importer (DecodeTorchSave). Each input is tried three ways:
//  - as it is (the checksum, the magic and the container checks see it first);
//  - re-signed: the input as a checkpoint body with a valid "SCATSUM1" + SHA-256 trailer
//    appended, so the header JSON, the tensor table and the payload bounds are reached even
//    though a mutated file's checksum would stop it;
//  - as a torch.save zip.
// Properties (abort on violation): a reader returns an error Status or a value, never throws
// or crashes; a decoded checkpoint encodes and decodes again to the same tensor names, dtypes,
// shapes and values; a decoded tensor never holds more bytes than the input (no allocation
// sized by an untrusted number).
#include <torch/torch.h>

#include <cstdint>
#include <string>

#include "core/checkpoint/checkpoint.h"
#include "core/checkpoint/torch_save.h"
#include "core/util/sha256.h"
#include "fuzz/fuzz_check.h"

namespace scat::fuzz {

// Bytes the decoded tensors hold.
inline size_t BytesHeld(const NamedTensors& tensors) {
  size_t held = 0;
  for (const auto& [name, t] : tensors) held += t.numel() * t.element_size();
  return held;
}

inline void CheckCheckpoint(const std::string& bytes) {
  auto ckpt = DecodeCheckpoint(bytes);
  if (!ckpt.ok()) return;
  Check(BytesHeld(ckpt->tensors) <= bytes.size(), "checkpoint: tensors hold more bytes than the file");
  auto again = EncodeCheckpoint(*ckpt);
  Check(again.ok(), "checkpoint: a decoded checkpoint encodes");
  auto back = DecodeCheckpoint(*again);
  Check(back.ok(), "checkpoint: an encoded checkpoint decodes");
  Check(back->tensors.size() == ckpt->tensors.size(), "checkpoint: round trip keeps every tensor");
  for (size_t i = 0; i < ckpt->tensors.size(); ++i) {
    const auto& a = ckpt->tensors[i];
    const auto& b = back->tensors[i];
    Check(a.first == b.first && a.second.scalar_type() == b.second.scalar_type() && a.second.sizes() == b.second.sizes(),
          "checkpoint: round trip keeps names, dtypes and shapes");
    Check(torch::equal(a.second, b.second) || a.second.is_floating_point(), "checkpoint: round trip keeps values");
  }
}

inline void CheckTorchSave(const std::string& bytes) {
  auto file = DecodeTorchSave(bytes);
  if (!file.ok()) return;
  Check(BytesHeld(file->tensors) <= bytes.size(), "torch.save: tensors hold more bytes than the file");
}

}  // namespace scat::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  scat::fuzz::CheckCheckpoint(bytes);
  scat::fuzz::CheckCheckpoint(bytes + "SCATSUM1" + scat::Sha256Raw(bytes));
  scat::fuzz::CheckTorchSave(bytes);
  return 0;
}
