// ServerOptions: defaults, YAML over defaults, strictness about unknown keys and bad values,
// and the one option table the flags, --set, --print-config and docs/server.md come from.
#include "server/config/server_options.h"

#include <gtest/gtest.h>

#include <set>

#include "tests/test_util.h"

namespace scat::serve {
namespace {

TEST(ServerOptions, DocumentedDefaults) {
  ServerOptions o;
  EXPECT_EQ(o.port, 50051);
  EXPECT_EQ(o.metrics_port, 9090);
  EXPECT_EQ(o.max_message_bytes, 64LL << 20);
  EXPECT_EQ(o.max_pixels, 16LL << 20);
  EXPECT_EQ(o.batching.max_batch_size, 8);
  EXPECT_EQ(o.batching.max_queue_delay_us, 0);
  EXPECT_EQ(o.batching.max_queue_size, 64);
  EXPECT_EQ(o.batching.inference_threads, 1);
  EXPECT_EQ(o.drain_grace_seconds, 30);
  EXPECT_EQ(o.batching.probe_idle_us, 100000);
  EXPECT_EQ(o.watch_interval_seconds, 0);  // no file watching
  EXPECT_EQ(o.probe.interval_seconds, 0);  // no live probe
  EXPECT_EQ(o.probe.corruptions, (std::vector<std::string>{"fog", "motion_blur", "gaussian_noise", "jpeg_compression"}));
  EXPECT_EQ(o.probe.severities, (std::vector<int>{1, 3, 5}));
  EXPECT_EQ(o.probe.max_canary_frames, 4);
  EXPECT_TRUE(o.tls_cert_file.empty());
  EXPECT_FALSE(o.tls_require_client_cert);
  EXPECT_EQ(o.estimator.precision, "fp32");
  EXPECT_EQ(o.Validate().code(), StatusCode::kInvalidArgument);  // no model yet
  o.model_path = "m.ckpt";
  EXPECT_TRUE(o.Validate().ok());
}

TEST(ServerOptions, YamlOverridesDefaults) {
  ServerOptions o;
  ASSERT_TRUE(ApplyYamlText(R"(
model: { path: models/x.ckpt, warmup_runs: 3, device: cpu }
server: { port: 6000, max_pixels: 1000, drain_grace_seconds: 2.5 }
batching: { max_batch_size: 4, max_queue_delay_us: 500, inference_threads: 2 }
metrics: { port: -1 }
)",
                            &o)
                  .ok());
  EXPECT_EQ(o.model_path, "models/x.ckpt");
  EXPECT_EQ(o.warmup_runs, 3);
  EXPECT_EQ(o.port, 6000);
  EXPECT_EQ(o.max_pixels, 1000);
  EXPECT_DOUBLE_EQ(o.drain_grace_seconds, 2.5);
  EXPECT_EQ(o.batching.max_batch_size, 4);
  EXPECT_EQ(o.batching.max_queue_delay_us, 500);
  EXPECT_EQ(o.batching.inference_threads, 2);
  EXPECT_EQ(o.metrics_port, -1);
  EXPECT_EQ(o.batching.max_queue_size, 64);  // untouched
  EXPECT_TRUE(o.Validate().ok());
}

TEST(ServerOptions, ProbeWatchAndTlsFromYaml) {
  ServerOptions o;
  o.model_path = "m.ckpt";
  ASSERT_TRUE(ApplyYamlText(R"(
model: { watch_interval_seconds: 2.5 }
server: { tls_cert_file: s.pem, tls_key_file: s.key, tls_client_ca_file: ca.pem, tls_require_client_cert: true }
batching: { probe_idle_us: 5000 }
probe: { interval_seconds: 60, canary_dir: canaries, corruptions: [snow, pixelate], severities: [2],
         min_mrr: 75.5, max_canary_frames: 2, seed: 7 }
)",
                            &o)
                  .ok());
  EXPECT_DOUBLE_EQ(o.watch_interval_seconds, 2.5);
  EXPECT_EQ(o.tls_cert_file, "s.pem");
  EXPECT_EQ(o.tls_key_file, "s.key");
  EXPECT_EQ(o.tls_client_ca_file, "ca.pem");
  EXPECT_TRUE(o.tls_require_client_cert);
  EXPECT_EQ(o.batching.probe_idle_us, 5000);
  EXPECT_DOUBLE_EQ(o.probe.interval_seconds, 60);
  EXPECT_EQ(o.probe.canary_dir, "canaries");
  EXPECT_EQ(o.probe.corruptions, (std::vector<std::string>{"snow", "pixelate"}));
  EXPECT_EQ(o.probe.severities, (std::vector<int>{2}));
  EXPECT_DOUBLE_EQ(o.probe.min_mrr, 75.5);
  EXPECT_EQ(o.probe.max_canary_frames, 2);
  EXPECT_EQ(o.probe.seed, 7u);
  EXPECT_TRUE(o.Validate().ok());
  ASSERT_TRUE(ApplyYamlText("probe: { corruptions: [smog] }", &o).ok());
  EXPECT_EQ(o.Validate().message().rfind("probe: unknown corruption 'smog'", 0), 0u) << o.Validate().message();
  ASSERT_TRUE(ApplyYamlText("probe: { corruptions: [all] }\nmodel: { watch_interval_seconds: -1 }", &o).ok());
  EXPECT_EQ(o.Validate().message(), "watch_interval_seconds must not be negative");
}

TEST(ServerOptions, UnknownKeysAndBadValuesAreErrors) {
  ServerOptions o;
  Status s = ApplyYamlText("batching: { max_batch: 4 }", &o);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "config: unknown option 'batching.max_batch' (scat-serve --help lists them)");
  s = ApplyYamlText("serving: {}", &o);
  EXPECT_EQ(s.message(), "config: unknown option 'serving' (scat-serve --help lists them)");
  s = ApplyYamlText("server: { port: fifty }", &o);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "config: option 'server.port': 'fifty' is not an integer");
  s = ApplyYamlText("probe: { severities: [1, x] }", &o);
  EXPECT_EQ(s.message(), "config: option 'probe.severities': 'x' is not an integer");
  s = ApplyYamlText("server: { port: [1, 2] }", &o);
  EXPECT_EQ(s.message(), "config: option 'server.port' must be a single value");
  EXPECT_EQ(ApplyYamlFile("/nonexistent/serve.yaml", &o).code(), StatusCode::kNotFound);
  // A key that is itself a map is an error, not an uncaught yaml-cpp exception.
  s = ApplyYamlText("? {a: 1}\n: 2\n", &o);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s;
  s = ApplyYamlText("model:\n  ? [x, y]\n  : 3\n", &o);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s;
}

// One table gives everything: each option once, flags unique, its own YAML (what
// --print-config prints) loads back to the same options, dotted keys and --set text work for
// lists too, and docs/server.md's options table is the table's Markdown.
TEST(ServerOptions, OneTableForYamlFlagsOverridesAndTheDocs) {
  const auto& table = ServerOptionTable();
  std::set<std::string> keys, flags;
  for (const auto& i : table.Info()) {
    EXPECT_TRUE(keys.insert(i.key).second) << i.key;
    EXPECT_FALSE(i.description.empty()) << i.key;
    if (!i.flag.empty()) {
      EXPECT_TRUE(flags.insert(i.flag).second) << i.flag;
    }
  }
  EXPECT_GE(keys.size(), 40u);
  ServerOptions o;
  ASSERT_TRUE(table.ApplyOverride(&o, "probe.corruptions=snow, fog").ok());
  ASSERT_TRUE(table.ApplyOverride(&o, "probe.severities=2,4").ok());
  ASSERT_TRUE(ApplyYamlText("server.port: 6000\nbatching: { max_queue_delay_us: 250 }\nprobe: { seed: 4000000000 }", &o).ok());
  EXPECT_EQ(o.probe.corruptions, (std::vector<std::string>{"snow", "fog"}));
  EXPECT_EQ(o.probe.severities, (std::vector<int>{2, 4}));
  EXPECT_EQ(o.port, 6000);
  EXPECT_EQ(o.batching.max_queue_delay_us, 250);
  EXPECT_EQ(o.probe.seed, 4000000000u);
  ServerOptions back;
  ASSERT_TRUE(ApplyYamlText(table.ToYaml(o), &back).ok()) << table.ToYaml(o);
  EXPECT_EQ(table.ToJson(back), table.ToJson(o));
  EXPECT_NE(table.ToJson(back), table.ToJson(ServerOptions{}));
  EXPECT_EQ(table.ApplyOverride(&o, "server.port").message(), "override 'server.port' is not key=value");
  EXPECT_TRUE(scat::testing::GeneratedDocsBlockIs("docs/server.md", "server-options", table.Markdown()));
}

// Found by the server_config fuzz replay: a list item that YAML must quote in a flow
// sequence ("ll]") made --print-config write YAML that does not load.
TEST(ServerOptions, PrintedListsQuoteWhatYamlNeeds) {
  const auto& table = ServerOptionTable();
  ServerOptions o;
  ASSERT_TRUE(ApplyYamlText("probe:\n  corruptions: ll]\n", &o).ok());
  ASSERT_EQ(o.probe.corruptions, (std::vector<std::string>{"ll]"}));
  ServerOptions back;
  ASSERT_TRUE(ApplyYamlText(table.ToYaml(o), &back).ok()) << table.ToYaml(o);
  EXPECT_EQ(back.probe.corruptions, o.probe.corruptions);
}

// model.precision: read from YAML and checked before any model is loaded; bf16 only where
// the CPU has native bfloat16.
TEST(ServerOptions, PrecisionIsValidated) {
  ServerOptions o;
  ASSERT_TRUE(ApplyYamlText("model: { path: m.ckpt, precision: auto }", &o).ok());
  EXPECT_EQ(o.estimator.precision, "auto");
  EXPECT_TRUE(o.Validate().ok());
  o.estimator.precision = "fp8";
  EXPECT_EQ(o.Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(o.Validate().message(), "model.precision: precision must be fp32, bf16 or auto, got 'fp8'");
  o.estimator.precision = "bf16";
  EXPECT_EQ(o.Validate().code(), CpuHasNativeBf16() ? StatusCode::kOk : StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace scat::serve
