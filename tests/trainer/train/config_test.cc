// The option table, YAML and --set overrides, validation, and the JSON round trip that
// checkpoints rely on.
#include <gtest/gtest.h>

#include "core/io/file.h"
#include "tests/test_util.h"
#include "trainer/data/samples.h"
#include "trainer/train/config.h"

namespace scat::train {
namespace {

TEST(TrainConfigTest, EveryOptionHasADescriptionAndReadsBackItsDefault) {
  const auto& table = TrainOptions().Info();
  EXPECT_GE(table.size(), 40u);
  TrainConfig c;
  for (const auto& o : table) {
    EXPECT_FALSE(o.description.empty()) << o.key;
    EXPECT_TRUE(SetOption(&c, o.key, o.default_value).ok()) << o.key << " = " << o.default_value;
  }
  EXPECT_EQ(ConfigToJson(c), ConfigToJson(TrainConfig{}));
  EXPECT_TRUE(ValidateConfig(TrainConfig{}).ok());
}

TEST(TrainConfigTest, TheDocsTableIsTheOptionTable) {
  EXPECT_TRUE(scat::testing::GeneratedDocsBlockIs("docs/training.md", "train-options", TrainOptions().Markdown()));
}

TEST(TrainConfigTest, YamlNestedAndDottedThenOverridesWin) {
  TrainConfig c;
  ASSERT_TRUE(LoadConfigYaml(&c, "train:\n  batch_size: 4\n  learning_rate: 2.5e-4\nmodel.width: 320\nloss:\n  automask: false\n").ok());
  EXPECT_EQ(c.batch_size, 4);
  EXPECT_DOUBLE_EQ(c.learning_rate, 2.5e-4);
  EXPECT_EQ(c.width, 320);
  EXPECT_FALSE(c.automask);
  ASSERT_TRUE(ApplyOverride(&c, "train.batch_size=8").ok());
  EXPECT_EQ(c.batch_size, 8);
  ASSERT_TRUE(ApplyOverride(&c, "data.root=/a=b").ok());
  EXPECT_EQ(c.data_root, "/a=b");
}

TEST(TrainConfigTest, ErrorsNameTheKeyAndTheValue) {
  TrainConfig c;
  auto unknown = ApplyOverride(&c, "train.batchsize=4");
  EXPECT_EQ(unknown.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(unknown.message().find("train.batchsize"), std::string::npos);
  auto not_int = ApplyOverride(&c, "train.batch_size=four");
  EXPECT_EQ(not_int.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(not_int.message().find("'four'"), std::string::npos);
  EXPECT_EQ(ApplyOverride(&c, "no_equals").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(LoadConfigYaml(&c, "train: [1, 2").code(), StatusCode::kInvalidArgument);
  testing::TempDir dir;
  EXPECT_EQ(LoadConfigFile(&c, dir / "missing.yaml").code(), StatusCode::kNotFound);

  TrainConfig size;
  size.width = 100;
  auto bad = ValidateConfig(size);
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("multiples of 32"), std::string::npos);
  TrainConfig ids;
  ids.frame_ids = "-1,0,1";
  EXPECT_EQ(ValidateConfig(ids).code(), StatusCode::kInvalidArgument);
  // 's' is the stereo frame, once; other words are not frame ids.
  auto stereo = ParseFrameIds("0,-1,1,s");
  ASSERT_TRUE(stereo.ok()) << stereo.status();
  EXPECT_EQ(*stereo, (std::vector<int>{0, -1, 1, kStereoFrameId}));
  EXPECT_EQ(ParseFrameIds("0,s,s").status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(ParseFrameIds("0,x").status().message().find("'x' is not an integer or 's'"), std::string::npos);
  TrainConfig baseline;
  baseline.stereo_baseline = 0;
  EXPECT_EQ(ValidateConfig(baseline).code(), StatusCode::kInvalidArgument);
  TrainConfig warmup;
  warmup.stereo_warmup_steps = 100;  // without 's'
  auto no_stereo = ValidateConfig(warmup);
  EXPECT_EQ(no_stereo.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(no_stereo.message().find("needs the stereo frame"), std::string::npos) << no_stereo;
  warmup.frame_ids = "0,-1,1,s";
  EXPECT_TRUE(ValidateConfig(warmup).ok());
  warmup.mode = "supervised";
  EXPECT_EQ(ValidateConfig(warmup).code(), StatusCode::kInvalidArgument);
  // Offsets stay far from the stereo sentinel.
  EXPECT_EQ(ParseFrameIds("0,2147483647").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseFrameIds("0,-1001").status().code(), StatusCode::kInvalidArgument);
  TrainConfig mode;
  mode.mode = "magic";
  EXPECT_EQ(ValidateConfig(mode).code(), StatusCode::kInvalidArgument);
  // A string option must read back the same from config.yaml (found by the train_config
  // fuzz target: a non-UTF-8 value did not survive the YAML round trip).
  TrainConfig text;
  auto bytes = ApplyOverride(&text, "train.mode=sc\x99" "at");
  EXPECT_EQ(bytes.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bytes.message(), "option 'train.mode': the value is not printable UTF-8 text");
  EXPECT_EQ(LoadConfigYaml(&text, "output:\n  dir: \"runs/\\x10x\"\n").code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(ApplyOverride(&text, "output.dir=runs/d\xc3\xa9j\xc3\xa0").ok());
  // A key that is a map ("? : :" is a complex key) is an error, not an uncaught yaml-cpp
  // exception (found by the train_config fuzz target: it terminated scat-train).
  auto complex_key = LoadConfigYaml(&text, "train:\n ? : :\ns\"\n");
  EXPECT_EQ(complex_key.code(), StatusCode::kInvalidArgument) << complex_key;
  auto map_key = LoadConfigYaml(&text, "? {a: 1}\n: 2\n");
  EXPECT_EQ(map_key.code(), StatusCode::kInvalidArgument) << map_key;
  // The probe's noise families and its depth error.
  TrainConfig probe;
  probe.mode = "scat";
  probe.probe_noise = "low8,pink";
  auto pink = ValidateConfig(probe);
  EXPECT_EQ(pink.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(pink.message(), "scat.probe_noise: unknown probe noise 'pink' (white, grey, shift, low8, low32, gradient)");
  probe.probe_noise = "low8,gradient";
  EXPECT_TRUE(ValidateConfig(probe).ok());
  probe.probe_depth_error = true;
  auto no_probe = ValidateConfig(probe);
  EXPECT_EQ(no_probe.message(), "scat.probe_depth_error needs scat.random_probe_every_steps > 0 in mode ada or scat");
  probe.random_probe_every_steps = 5;
  EXPECT_TRUE(ValidateConfig(probe).ok());
  probe.mode = "baseline";
  EXPECT_EQ(ValidateConfig(probe).code(), StatusCode::kInvalidArgument);
}

TEST(TrainConfigTest, JsonAndYamlRoundTrips) {
  TrainConfig c;
  c.learning_rate = 0.1 + 0.2;  // not exactly representable in short decimal
  c.data_root = "/data/with space";
  c.max_steps = 123456789012;
  c.plot = false;
  auto back = ConfigFromJson(ConfigToJson(c));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(ConfigToJson(*back), ConfigToJson(c));
  TrainConfig from_yaml;
  ASSERT_TRUE(LoadConfigYaml(&from_yaml, ConfigToYaml(c)).ok()) << ConfigToYaml(c);
  EXPECT_EQ(ConfigToJson(from_yaml), ConfigToJson(c));
  EXPECT_EQ(ConfigFromJson(nlohmann::json{{"bogus", 1}}).status().code(), StatusCode::kInvalidArgument);
}

TEST(TrainConfigTest, FrameIds) {
  auto ids = ParseFrameIds("0,-1,1");
  ASSERT_TRUE(ids.ok());
  EXPECT_EQ(*ids, (std::vector<int>{0, -1, 1}));
  EXPECT_FALSE(ParseFrameIds("0").ok());
  EXPECT_FALSE(ParseFrameIds("0,x").ok());
}

// The default schedule (10x every 15 epochs) on 8 samples in batches of 4: 30 steps a decay.
TEST(TrainConfigTest, ScheduleWarningForShortEpochs) {
  TrainConfig c;
  EXPECT_EQ(ScheduleWarning(c, 2, 2000),
            "train.scheduler_step_epochs 15 is 30 steps at 2 batches per epoch: the learning rate falls 10x every 30 steps, "
            "to 0.001 of its start by step 90 of 2000; raise train.scheduler_step_epochs for a small training set");
  EXPECT_EQ(ScheduleWarning(c, 2, 90), "") << "the run ends before the third decay";
  EXPECT_EQ(ScheduleWarning(c, 220, 100000), "") << "TinyCity's 882 samples: 3300 steps a decay";
  c.scheduler_gamma = 1;
  EXPECT_EQ(ScheduleWarning(c, 2, 2000), "") << "no decay";
  c.scheduler_gamma = 0.5;
  c.scheduler_step_epochs = 100000;
  EXPECT_EQ(ScheduleWarning(c, 2, 2000), "");
}

TEST(TrainConfigTest, PoseNetworkOnlyWithATemporalSource) {
  TrainConfig c;
  EXPECT_TRUE(TrainsPoseNetwork(c, {0, -1, 1}));
  EXPECT_TRUE(TrainsPoseNetwork(c, {0, -1, 1, kStereoFrameId}));
  EXPECT_FALSE(TrainsPoseNetwork(c, {0, kStereoFrameId}));
  c.mode = "supervised";
  EXPECT_FALSE(TrainsPoseNetwork(c, {0, -1, 1}));
  c.pose_weight = 1;  // supervised pose pre-training
  EXPECT_TRUE(TrainsPoseNetwork(c, {0, -1, 1}));
  EXPECT_FALSE(TrainsPoseNetwork(c, {0, kStereoFrameId}));
  c.mode = "baseline";
  auto not_supervised = ValidateConfig(c);
  EXPECT_EQ(not_supervised.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(not_supervised.message().find("loss.pose_weight is for mode supervised"), std::string::npos) << not_supervised;
  c.pose_weight = 0;
  c.frame_ids = "0,s";
  c.freeze_depth_steps = 10;
  auto s = ValidateConfig(c);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("train.freeze_depth_steps trains only the pose network"), std::string::npos) << s;
}

}  // namespace
}  // namespace scat::train
