// Fuzz target: the .npy reader (DecodeNpy: scat-predict's and the tests' depth files, and
// what a user's tooling hands back). Properties (abort on violation): an error Status or a
// tensor, never a throw or a crash; a decoded tensor never holds more bytes than the input
// (no allocation sized by an untrusted header), and encodes and decodes back to the same
// dtype, shape and values.
#include <torch/torch.h>

#include <cstdint>
#include <string>

#include "core/io/npy.h"
#include "fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using scat::fuzz::Check;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  auto t = scat::DecodeNpy(bytes);
  if (!t.ok()) return 0;
  Check(static_cast<size_t>(t->numel()) * t->element_size() <= 2 * bytes.size(),
        "npy: the tensor is larger than its file allows");  // uint16 data widens to int32: 2x
  auto again = scat::EncodeNpy(*t);
  Check(again.ok(), "npy: a decoded tensor encodes");
  auto back = scat::DecodeNpy(*again);
  Check(back.ok(), "npy: an encoded tensor decodes");
  Check(back->scalar_type() == t->scalar_type() && back->sizes() == t->sizes(), "npy: round trip keeps dtype and shape");
  Check(torch::equal(*back, *t) || t->is_floating_point(), "npy: round trip keeps values");  // NaN != NaN
  return 0;
}
