#include "core/checkpoint/metadata.h"

#include <ctime>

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

StatusOr<CheckpointMetadata> CheckpointMetadata::FromJson(const json& j) {
  CheckpointMetadata m;
  try {
    m.format_version = j.at("format_version").get<int>();
    if (m.format_version > kCheckpointFormatVersion || m.format_version < 1)
      return UnimplementedError("checkpoint metadata format_version " + std::to_string(m.format_version) +
                                " is not supported (this build reads 1.." +
                                std::to_string(kCheckpointFormatVersion) + ")");
    m.project_version = j.value("project_version", "");
    m.created_at = j.value("created_at", "");
    const json& a = j.at("architecture");
    m.architecture.num_layers = a.at("num_layers").get<int>();
    m.architecture.kappa = a.at("kappa").get<double>();
    ASSIGN_OR_RETURN(m.architecture.kappa_form, ParseKappaForm(a.at("kappa_form").get<std::string>()));
    m.architecture.height = a.at("height").get<int>();
    m.architecture.width = a.at("width").get<int>();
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
  }
  Status v = m.architecture.Validate();
  if (!v.ok()) return v.WithContext("checkpoint metadata architecture");
  return m;
}

}  // namespace scat
