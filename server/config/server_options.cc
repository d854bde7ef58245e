#include "server/config/server_options.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <functional>
#include <map>

namespace scat::serve {
namespace {

using Setter = std::function<void(const YAML::Node&)>;

template <typename T>
Setter Set(T* field) {
  return [field](const YAML::Node& n) { *field = n.as<T>(); };
}

Status ApplySection(const YAML::Node& section, const std::string& name, const std::map<std::string, Setter>& keys) {
  if (!section.IsMap()) return InvalidArgumentError("config: '" + name + "' must be a mapping");
  for (const auto& kv : section) {
    const std::string key = kv.first.as<std::string>();
    auto it = keys.find(key);
    if (it == keys.end()) return InvalidArgumentError("config: unknown key '" + name + "." + key + "'");
    try {
      it->second(kv.second);
    } catch (const YAML::Exception& e) {
      return InvalidArgumentError("config: bad value for '" + name + "." + key + "': " + e.what());
    }
  }
  return Status::Ok();
}

Status ApplyNode(const YAML::Node& root, ServerOptions* o) {
  if (root.IsNull()) return Status::Ok();
  if (!root.IsMap()) return InvalidArgumentError("config: the top level must be a mapping");
  const std::map<std::string, std::map<std::string, Setter>> sections = {
      {"model",
       {{"path", Set(&o->model_path)},
        {"dir", Set(&o->model_dir)},
        {"device", Set(&o->estimator.device)},
        {"fast_path", Set(&o->estimator.fast_path)},
        {"precision", Set(&o->estimator.precision)},
        {"warmup_runs", Set(&o->warmup_runs)},
        {"input_width", Set(&o->estimator.input_width)},
        {"input_height", Set(&o->estimator.input_height)},
        {"watch_interval_seconds", Set(&o->watch_interval_seconds)}}},
      {"server",
       {{"host", Set(&o->host)},
        {"port", Set(&o->port)},
        {"max_message_bytes", Set(&o->max_message_bytes)},
        {"max_pixels", Set(&o->max_pixels)},
        {"max_concurrent_streams", Set(&o->max_concurrent_streams)},
        {"max_connection_age_seconds", Set(&o->max_connection_age_seconds)},
        {"stream_window", Set(&o->stream_window)},
        {"drain_grace_seconds", Set(&o->drain_grace_seconds)},
        {"drain_delay_seconds", Set(&o->drain_delay_seconds)},
        {"torch_threads", Set(&o->torch_threads)},
        {"auth_token_file", Set(&o->auth_token_file)},
        {"auth_scope", Set(&o->auth_scope)},
        {"tls_cert_file", Set(&o->tls_cert_file)},
        {"tls_key_file", Set(&o->tls_key_file)},
        {"tls_client_ca_file", Set(&o->tls_client_ca_file)},
        {"tls_require_client_cert", Set(&o->tls_require_client_cert)}}},
      {"batching",
       {{"max_batch_size", Set(&o->batching.max_batch_size)},
        {"max_queue_delay_us", Set(&o->batching.max_queue_delay_us)},
        {"max_queue_size", Set(&o->batching.max_queue_size)},
        {"max_background_queue_size", Set(&o->batching.max_background_queue_size)},
        {"inference_threads", Set(&o->batching.inference_threads)},
        {"probe_idle_us", Set(&o->batching.probe_idle_us)}}},
      {"metrics", {{"host", Set(&o->metrics_host)}, {"port", Set(&o->metrics_port)}}},
      {"probe",
       {{"interval_seconds", Set(&o->probe.interval_seconds)},
        {"canary_dir", Set(&o->probe.canary_dir)},
        {"max_canary_frames", Set(&o->probe.max_canary_frames)},
        {"corruptions", Set(&o->probe.corruptions)},
        {"severities", Set(&o->probe.severities)},
        {"min_mrr", Set(&o->probe.min_mrr)},
        {"seed", Set(&o->probe.seed)}}},
  };
  for (const auto& kv : root) {
    const std::string name = kv.first.as<std::string>();
    auto it = sections.find(name);
    if (it == sections.end()) return InvalidArgumentError("config: unknown section '" + name + "'");
    RETURN_IF_ERROR(ApplySection(kv.second, name, it->second));
  }
  return Status::Ok();
}

}  // namespace

Status ServerOptions::Validate() const {
  if (model_path.empty()) return InvalidArgumentError("model path is required (--model or model.path)");
  if (auto p = ParsePrecision(estimator.precision); !p.ok()) return p.status().WithContext("model.precision");
  if (port < 0 || port > 65535) return InvalidArgumentError("port must be in 0-65535");
  if (metrics_port < -1 || metrics_port > 65535) return InvalidArgumentError("metrics port must be in -1-65535");
  if (max_message_bytes < 1024 || max_message_bytes > (1LL << 31) - 1)
    return InvalidArgumentError("max_message_bytes must be in 1 KiB - 2 GiB");
  if (max_pixels < 1) return InvalidArgumentError("max_pixels must be positive");
  if (max_concurrent_streams < 1) return InvalidArgumentError("max_concurrent_streams must be at least 1");
  if (!(max_connection_age_seconds >= 0 && max_connection_age_seconds <= 86400 * 365))
    return InvalidArgumentError("max_connection_age_seconds must be in 0 - 1 year (0 = never)");
  if (stream_window < 1) return InvalidArgumentError("stream_window must be at least 1");
  if (drain_grace_seconds < 0 || drain_delay_seconds < 0)
    return InvalidArgumentError("drain times must not be negative");
  if (warmup_runs < 1) return InvalidArgumentError("warmup_runs must be at least 1");
  if (torch_threads < 0) return InvalidArgumentError("torch_threads must not be negative");
  if (auth_scope != "all" && auth_scope != "admin")
    return InvalidArgumentError("auth_scope must be 'all' or 'admin', got '" + auth_scope + "'");
  if (watch_interval_seconds < 0) return InvalidArgumentError("watch_interval_seconds must not be negative");
  if (tls_cert_file.empty() != tls_key_file.empty())
    return InvalidArgumentError("tls_cert_file and tls_key_file go together (both or neither)");
  if (!tls_client_ca_file.empty() && tls_cert_file.empty())
    return InvalidArgumentError("tls_client_ca_file needs TLS (tls_cert_file and tls_key_file)");
  if (tls_require_client_cert && tls_client_ca_file.empty())
    return InvalidArgumentError("tls_require_client_cert needs tls_client_ca_file");
  if (batching.probe_idle_us < 0) return InvalidArgumentError("probe_idle_us must not be negative");
  RETURN_IF_ERROR(probe.Validate());
  return Status::Ok();
}

// ApplyNode with yaml-cpp's exceptions outside the value setters (a key that is itself a
// map or a sequence, found by fuzzing the trainer's twin of this reader) as errors.
Status ApplyNodeChecked(const YAML::Node& root, ServerOptions* options) {
  try {
    return ApplyNode(root, options);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(std::string("config: ") + e.what());
  }
}

Status ApplyYamlText(const std::string& text, ServerOptions* options) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(std::string("config: not valid YAML: ") + e.what());
  }
  return ApplyNodeChecked(root, options);
}

Status ApplyYamlFile(const std::string& path, ServerOptions* options) {
  if (!std::filesystem::exists(path)) return NotFoundError("config file not found: " + path);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError("config " + path + ": not valid YAML: " + e.what());
  }
  return ApplyNodeChecked(root, options).WithContext(path);
}

}  // namespace scat::serve
