// A short self-supervised training on TinyCity (a few minutes on 2 cores, 192x64) lowers the
// test-split abs_rel clearly below the untrained network's (which scores like the "median
// depth everywhere" baseline). Labelled `slow`: SCAT_TEST_LABELS=slow scripts/test.sh.
//
// The training uses the temporal neighbours and the stereo partner (frame ids 0,-1,1,s,
// Monodepth2's "MS") with a 200-step stereo warm-up, so the depth is metric through the
// checkpoint's depth_scale: the test also evaluates it without median scaling. Monocular
// alone does not get there in 600 steps from scratch: the road straight ahead, near the focus
// of expansion, moves a fraction of a pixel between frames at this size, the automask drops
// it, and the network leaves it at the far end of its range (abs_rel 0.49-0.55 against 0.43
// untrained, docs/training.md); the 0.54 m baseline makes every pixel's depth observable.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/io/file.h"
#include "tests/test_util.h"

namespace scat {
namespace {

std::string Bin(const std::string& name) { return testing::BinDir() + "/" + name; }

double AbsRel(const std::string& json_path) {
  auto text = ReadFile(json_path);
  EXPECT_TRUE(text.ok()) << json_path;
  if (!text.ok()) return -1;
  auto j = nlohmann::json::parse(*text);
  // scat-eval's JSON: the mean errors of the model under "errors" (or at the top level).
  const auto& e = j.contains("errors") ? j["errors"] : j;
  return e.at("abs_rel").get<double>();
}

TEST(ShortTrainingTest, TinyCityAbsRelDropsClearlyBelowTheUntrainedNetwork) {
  testing::TempDir dir;
  const std::string data = dir / "tinycity";
  auto synth = testing::Exec(Bin("scat-synth") + " --output " + data +
                             " --sequences 8 --frames 40 --width 192 --height 64 --seed 11");
  ASSERT_EQ(synth.code, 0) << synth.output;
  const std::string split = data + "/splits/test_files.txt";

  auto init = testing::Exec(Bin("scat-init-model") + " --output " + (dir / "untrained.ckpt") +
                            " --width 192 --height 64 --seed 0");
  ASSERT_EQ(init.code, 0) << init.output;
  auto e0 = testing::Exec(Bin("scat-eval") + " --model " + (dir / "untrained.ckpt") + " --data " + data + " --split " +
                          split + " --gt annotated --json " + (dir / "untrained.json"));
  ASSERT_EQ(e0.code, 0) << e0.output;

  auto train = testing::Exec(Bin("scat-train") + " --data " + data + " --output " + (dir / "run") +
                             " --set model.width=192 --set model.height=64 --set train.batch_size=4"
                             " --set train.max_steps=600 --set train.epochs=100 --set data.val_split=none"
                             " --set output.log_every_steps=50 --set train.seed=1 --set data.frame_ids=0,-1,1,s"
                             " --set train.stereo_warmup_steps=200");
  ASSERT_EQ(train.code, 0) << train.output;
  auto e1 = testing::Exec(Bin("scat-eval") + " --model " + (dir / "run/last.ckpt") + " --data " + data + " --split " +
                          split + " --gt annotated --json " + (dir / "trained.json"));
  ASSERT_EQ(e1.code, 0) << e1.output;

  auto e2 = testing::Exec(Bin("scat-eval") + " --model " + (dir / "run/last.ckpt") + " --data " + data + " --split " +
                          split + " --gt annotated --no-median-scaling --json " + (dir / "metric.json"));
  ASSERT_EQ(e2.code, 0) << e2.output;

  const double before = AbsRel(dir / "untrained.json"), after = AbsRel(dir / "trained.json");
  const double metric = AbsRel(dir / "metric.json");
  std::printf("TinyCity test abs_rel: untrained %.4f, after 600 steps %.4f (metres, no median scaling: %.4f)\n", before,
              after, metric);
  EXPECT_GT(before, 0.0);
  EXPECT_LT(after, 0.8 * before);
  // In metres (depth_scale 5.4 m per unit) nearly as good as median-scaled: the scale is the baseline's.
  EXPECT_LT(metric, 0.8 * before);
  EXPECT_LT(metric, after * 1.2);
}

}  // namespace
}  // namespace scat
