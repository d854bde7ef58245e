// Fuzz target: scat-serve's YAML configuration (ApplyYamlText: what `scat-serve --config`
// feeds the one option table) and its validation.
// Properties (abort on violation): loading returns an error Status or options, never throws
// or crashes; Validate then answers without crashing; loaded options survive --print-config
// (ToYaml → ApplyYaml gives the same JSON) and JSON (ToJson → FromJson), so a printed
// configuration serves the same server.
#include <cstdint>
#include <string>

#include "fuzz/fuzz_check.h"
#include "server/config/server_options.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scat::serve;
  const std::string text(reinterpret_cast<const char*>(data), size);
  ServerOptions o;
  if (!ApplyYamlText(text, &o).ok()) return 0;
  (void)o.Validate();
  const auto& table = ServerOptionTable();
  const auto json = table.ToJson(o);
  ServerOptions from_yaml;
  scat::fuzz::Check(ApplyYamlText(table.ToYaml(o), &from_yaml).ok(), "server config: its own YAML loads");
  scat::fuzz::Check(table.ToJson(from_yaml) == json, "server config: YAML round trip keeps every option");
  ServerOptions from_json;
  scat::fuzz::Check(table.FromJson(&from_json, json).ok(), "server config: its own JSON loads");
  scat::fuzz::Check(table.ToJson(from_json) == json, "server config: JSON round trip keeps every option");
  return 0;
}
