// The checkpoint fuzz target (fuzz/checkpoint_fuzz.cc) replayed in the ordinary build: a real
// .ckpt (the container with full metadata and three small tensors) and a real torch.save file (written by
// EncodeTorchSave, as Python's torch.save writes a state dict) decode, and 1,500
// deterministic mutants of each run through the target, whose properties abort the test on
// any violation (a throw, a crash, a round trip that changes a tensor, a tensor larger than
// its file). scripts/fuzz.sh runs the same target under libFuzzer with AddressSanitizer and
// UBSan.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/io/file.h"
#include "fuzz/checkpoint_fuzz.cc"
#include "fuzz/mutate.h"

namespace scat {
namespace {

std::vector<std::string> Seeds() {
  torch::manual_seed(3);
  Checkpoint c;  // a real container with real metadata, a few small tensors (a whole R18 is 45 MB)
  c.metadata.training_mode = "baseline";
  c.metadata.architecture.width = 64;
  c.metadata.architecture.height = 64;
  c.tensors = {{"depth.encoder.conv1.weight", torch::randn({4, 3, 3, 3})},
               {"depth.encoder.bn1.num_batches_tracked", torch::tensor(5, torch::kLong)},
               {"depth.decoder.dispconv.0.bias", torch::zeros({1}, torch::kDouble)}};
  auto ckpt = EncodeCheckpoint(c);
  EXPECT_TRUE(ckpt.ok());
  TorchSaveFile f;
  f.tensors = {{"conv1.weight", torch::randn({4, 3, 3, 3})}, {"bn1.num_batches_tracked", torch::tensor(5, torch::kLong)}};
  f.scalars = {{"height", 192}, {"width", 640}};
  auto pth = EncodeTorchSave(f);
  EXPECT_TRUE(pth.ok());
  return {ckpt.ok() ? *ckpt : "", pth.ok() ? *pth : ""};
}

TEST(CheckpointFuzzReplay, SeedsDecodeAndMutantsKeepTheProperties) {
  const auto seeds = Seeds();
  // scripts/fuzz.sh takes its seed corpus from here (SCAT_FUZZ_SEED_DIR).
  if (const char* dir = std::getenv("SCAT_FUZZ_SEED_DIR")) {
    ASSERT_TRUE(WriteFileAtomic(std::string(dir) + "/seed.ckpt", seeds[0]).ok());
    ASSERT_TRUE(WriteFileAtomic(std::string(dir) + "/seed.pth", seeds[1]).ok());
  }
  ASSERT_TRUE(DecodeCheckpoint(seeds[0]).ok());
  auto pth = DecodeTorchSave(seeds[1]);
  ASSERT_TRUE(pth.ok()) << pth.status();
  EXPECT_EQ(pth->tensors.size(), 2u);
  const auto r = fuzz::Replay(seeds, 1500, LLVMFuzzerTestOneInput, [](const std::string& in) {
    return DecodeCheckpoint(in + "SCATSUM1" + Sha256Raw(in)).ok() || DecodeTorchSave(in).ok();
  });
  ASSERT_EQ(r.failed, 0);
  EXPECT_EQ(r.total, 3000);
  EXPECT_LT(r.accepted, r.total);  // the mutants reach the readers' error paths
}

}  // namespace
}  // namespace scat
