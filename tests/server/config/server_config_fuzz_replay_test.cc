// The server_config fuzz target (fuzz/server_config_fuzz.cc) replayed in the ordinary build:
// the docs' example configuration, a dotted one, a list-heavy one and the defaults as
// --print-config writes them load, and 2,000 deterministic mutants of each run through the
// target, whose round-trip properties abort the test on any violation.
#include <gtest/gtest.h>

#include "fuzz/mutate.h"
#include "fuzz/server_config_fuzz.cc"

namespace scat::serve {
namespace {

std::vector<std::string> Seeds() {
  return {"model:   { path: models/default.ckpt, watch_interval_seconds: 5 }\n"
          "server:  { port: 50051, tls_cert_file: server.pem, tls_key_file: server.key, auth_token_file: token }\n"
          "batching: { max_batch_size: 8, max_queue_delay_us: 2000 }\n"
          "probe:   { interval_seconds: 300, canary_dir: canaries, corruptions: [fog, snow], severities: [1, 3, 5] }\n",
          "server.port: 6000\nmetrics.port: -1\nmodel.precision: auto\nprobe.seed: 7\n",
          "probe:\n  corruptions: [all]\n  severities: [5, 1]\n  min_mrr: 80.5\nserver:\n  tls_require_client_cert: true\n",
          ServerOptionTable().ToYaml(ServerOptions{})};
}

TEST(ServerConfigFuzzReplay, SeedsLoadAndMutantsKeepTheProperties) {
  const auto seeds = Seeds();
  for (const auto& s : seeds) {
    ServerOptions o;
    ASSERT_TRUE(ApplyYamlText(s, &o).ok()) << s;
  }
  const auto r = fuzz::Replay(seeds, 2000, LLVMFuzzerTestOneInput, [](const std::string& in) {
    ServerOptions o;
    return ApplyYamlText(in, &o).ok();
  });
  ASSERT_EQ(r.failed, 0);
  EXPECT_EQ(r.total, 8000);
  EXPECT_GT(r.accepted, 0);
  EXPECT_LT(r.accepted, r.total);
}

}  // namespace
}  // namespace scat::serve
