// Fuzz target: the trainer's YAML configuration (LoadConfigYaml, what `scat-train --config`
// and a resumed run's config.yaml feed it) and its validation.
// Properties (abort on violation): loading returns an error Status or a config, never throws
// or crashes; ValidateConfig then answers without crashing; a loaded config survives both of
// its serialisations unchanged (YAML → config → YAML → config, and → JSON → config give the
// same JSON), so a run's stored config.yaml resumes the same run.
#include <cstdint>
#include <string>

#include "fuzz/fuzz_check.h"
#include "trainer/train/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scat::train;
  const std::string text(reinterpret_cast<const char*>(data), size);
  TrainConfig c;
  if (!LoadConfigYaml(&c, text).ok()) return 0;
  (void)ValidateConfig(c);
  const auto json = ConfigToJson(c);
  TrainConfig from_yaml;
  scat::fuzz::Check(LoadConfigYaml(&from_yaml, ConfigToYaml(c)).ok(), "train config: its own YAML loads");
  scat::fuzz::Check(ConfigToJson(from_yaml) == json, "train config: YAML round trip keeps every option");
  auto from_json = ConfigFromJson(json);
  scat::fuzz::Check(from_json.ok(), "train config: its own JSON loads");
  scat::fuzz::Check(ConfigToJson(*from_json) == json, "train config: JSON round trip keeps every option");
  return 0;
}
