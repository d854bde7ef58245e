// The train_config fuzz target (fuzz/train_config_fuzz.cc) replayed in the ordinary build:
// the default configuration's YAML, a hand-written nested one and a dotted one load, and
// 2,000 deterministic mutants of each run through the target, whose round-trip properties
// abort the test on any violation. scripts/fuzz.sh runs the same target under libFuzzer with
// AddressSanitizer and UBSan.
#include <gtest/gtest.h>

#include "fuzz/mutate.h"
#include "fuzz/train_config_fuzz.cc"

namespace scat::train {
namespace {

std::vector<std::string> Seeds() {
  return {ConfigToYaml(TrainConfig{}),
          "train:\n  mode: scat\n  batch_size: 4\n  learning_rate: 1.0e-4\nscat:\n  epsilon: 135\n  probe_noise: low8,gradient\n"
          "data:\n  frame_ids: \"0,-1,1,s\"\n",
          "model.width: 320\nmodel.height: 96\naugment.gamma: 0.3\nloss.silog_lambda: 0.85\n"};
}

TEST(TrainConfigFuzzReplay, SeedsLoadAndMutantsKeepTheProperties) {
  const auto seeds = Seeds();
  for (const auto& s : seeds) {
    TrainConfig c;
    ASSERT_TRUE(LoadConfigYaml(&c, s).ok()) << s;
  }
  const auto r = fuzz::Replay(seeds, 2000, LLVMFuzzerTestOneInput, [](const std::string& in) {
    TrainConfig c;
    return LoadConfigYaml(&c, in).ok();
  });
  ASSERT_EQ(r.failed, 0);
  EXPECT_EQ(r.total, 6000);
  EXPECT_GT(r.accepted, 0);
  EXPECT_LT(r.accepted, r.total);
}

}  // namespace
}  // namespace scat::train
