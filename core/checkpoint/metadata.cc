#include "core/checkpoint/metadata.h"

#include <climits>
#include <ctime>
#include <optional>
#include <stdexcept>

#include "core/util/json_integer.h"

namespace scat {

using nlohmann::json;

std::string UtcTimestamp() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

json CheckpointMetadata::ToJson() const {
  const Architecture& a = architecture;
  return json{
      {"format_version", format_version},
      {"project_version", project_version},
      {"created_at", created_at},
      {"architecture",
       {{"num_layers", a.num_layers}, {"kappa", a.kappa}, {"kappa_form", KappaFormName(a.kappa_form)},
        {"height", a.height}, {"width", a.width}, {"min_depth", a.min_depth}, {"max_depth", a.max_depth}}},
      {"has_pose", has_pose},
      {"training", {{"mode", training_mode}, {"hyperparameters", hyperparameters}}},
      {"data", data},
      {"evaluation", evaluation},
      {"inference", {{"depth_scale", depth_scale}}},
      {"weights_sha256", weights_sha256},
  };
}

namespace {

// An integer field that fits an int; a float or an out-of-range number is refused (converting
// 1.9e29 to int is undefined behaviour: found by the checkpoint fuzzer, fuzz/known/).
int IntField(const json& object, const char* key) {
  const json& v = object.at(key);
  const std::optional<int64_t> i = JsonInteger(v, INT_MIN, INT_MAX);
  if (!i) throw std::range_error(std::string(key) + " must be an integer that fits 32 bits, got " + v.dump());
  return static_cast<int>(*i);
}

}  // namespace

StatusOr<CheckpointMetadata> CheckpointMetadata::FromJson(const json& j) {
  CheckpointMetadata m;
  try {
    m.format_version = IntField(j, "format_version");
    if (m.format_version > kCheckpointFormatVersion || m.format_version < 1)
      return UnimplementedError("checkpoint metadata format_version " + std::to_string(m.format_version) +
                                " is not supported (this build reads 1.." +
                                std::to_string(kCheckpointFormatVersion) + ")");
    m.project_version = j.value("project_version", "");
    m.created_at = j.value("created_at", "");
    const json& a = j.at("architecture");
    m.architecture.num_layers = IntField(a, "num_layers");
    m.architecture.kappa = a.at("kappa").get<double>();
    ASSIGN_OR_RETURN(m.architecture.kappa_form, ParseKappaForm(a.at("kappa_form").get<std::string>()));
    m.architecture.height = IntField(a, "height");
    m.architecture.width = IntField(a, "width");
    m.architecture.min_depth = a.at("min_depth").get<double>();
    m.architecture.max_depth = a.at("max_depth").get<double>();
    m.has_pose = j.at("has_pose").get<bool>();
    const json& t = j.at("training");
    m.training_mode = t.at("mode").get<std::string>();
    m.hyperparameters = t.value("hyperparameters", json::object());
    m.data = j.value("data", json::object());
    m.evaluation = j.value("evaluation", json::object());
    m.depth_scale = j.contains("inference") ? j["inference"].value("depth_scale", 1.0) : 1.0;
    m.weights_sha256 = j.value("weights_sha256", "");
  } catch (const json::exception& e) {
    return InvalidArgumentError(std::string("checkpoint metadata: ") + e.what());
  } catch (const std::range_error& e) {
    return InvalidArgumentError(std::string("checkpoint metadata: ") + e.what());
  }
  Status v = m.architecture.Validate();
  if (!v.ok()) return v.WithContext("checkpoint metadata architecture");
  return m;
}

}  // namespace scat
