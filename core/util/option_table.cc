// OptionTable's non-template core; see option_table.h.
#include "core/util/option_table.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <sstream>

#include "core/util/text_list.h"
#include "core/util/utf8.h"

namespace scat::options {
namespace {

std::string FormatDouble(double d) {
  // Shortest text that reads back to the same value.
  for (int p = 1; p <= 17; ++p) {
    std::ostringstream t;
    t.precision(p);
    t << d;
    if (std::strtod(t.str().c_str(), nullptr) == d) return t.str();
  }
  std::ostringstream os;
  os.precision(17);
  os << d;
  return os.str();
}

Status BadValue(const std::string& key, const std::string& text, const char* what) {
  return InvalidArgumentError("option '" + key + "': '" + text + "' is not " + what);
}

StatusOr<long long> ParseInteger(const std::string& key, const std::string& text, long long lo, long long hi,
                                 const char* what) {
  errno = 0;
  char* end = nullptr;
  const long long x = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0) return BadValue(key, text, "an integer");
  if (x < lo || x > hi) return BadValue(key, text, what);
  return x;
}

Status CheckText(const std::string& key, const std::string& text) {
  // Stored in YAML and JSON files (config.yaml, checkpoint metadata): it must read back the same.
  if (!IsPrintableUtf8(text)) return InvalidArgumentError("option '" + key + "': the value is not printable UTF-8 text");
  return Status::Ok();
}

const BoundOption* Find(const std::vector<BoundOption>& bound, const std::string& key) {
  for (const auto& b : bound)
    if (*b.key == key) return &b;
  return nullptr;
}

Status Unknown(const std::string& program, const std::string& key) {
  return InvalidArgumentError("unknown option '" + key + "' (" + program + " --help lists them)");
}

bool IsList(const OptionField& f) {
  return std::holds_alternative<std::vector<std::string>*>(f) || std::holds_alternative<std::vector<int>*>(f);
}

Status LoadNode(const std::vector<BoundOption>& bound, const std::string& program, const YAML::Node& node,
                const std::string& prefix) {
  if (!node.IsMap()) return InvalidArgumentError("option '" + prefix + "' must be a map");
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) return InvalidArgumentError("configuration: a key must be a plain name");
    const std::string name = kv.first.Scalar();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    const YAML::Node& v = kv.second;
    if (v.IsMap()) {
      bool section = false;
      for (const auto& b : bound) section = section || b.key->rfind(key + ".", 0) == 0;
      if (!section) return Unknown(program, key);
      RETURN_IF_ERROR(LoadNode(bound, program, v, key));
    } else if (v.IsScalar()) {
      RETURN_IF_ERROR(Set(bound, program, key, v.Scalar()));
    } else if (v.IsNull()) {
      RETURN_IF_ERROR(Set(bound, program, key, ""));
    } else if (v.IsSequence()) {
      const BoundOption* b = Find(bound, key);
      if (b == nullptr) return Unknown(program, key);
      if (!IsList(b->field)) return InvalidArgumentError("option '" + key + "' must be a single value");
      std::string text;
      for (const auto& item : v) {
        if (!item.IsScalar()) return InvalidArgumentError("option '" + key + "' must be a list of values");
        if (item.Scalar().find(',') != std::string::npos)
          return BadValue(key, item.Scalar(), "one list item (it holds a comma)");
        text += (text.empty() ? "" : ",") + item.Scalar();
      }
      RETURN_IF_ERROR(Parse(b->field, key, text));
    } else {
      return InvalidArgumentError("option '" + key + "' must be a value");
    }
  }
  return Status::Ok();
}

}  // namespace

OptionType TypeOf(const OptionField& f) {
  switch (f.index()) {
    case 0:
    case 1:
    case 2:
      return OptionType::kInt;
    case 3:
      return OptionType::kDouble;
    case 4:
      return OptionType::kBool;
    case 5:
      return OptionType::kString;
    case 6:
      return OptionType::kStringList;
    default:
      return OptionType::kIntList;
  }
}

std::string Format(const OptionField& f) {
  switch (f.index()) {
    case 0:
      return std::to_string(*std::get<int*>(f));
    case 1:
      return std::to_string(*std::get<int64_t*>(f));
    case 2:
      return std::to_string(*std::get<uint32_t*>(f));
    case 3:
      return FormatDouble(*std::get<double*>(f));
    case 4:
      return *std::get<bool*>(f) ? "true" : "false";
    case 5:
      return *std::get<std::string*>(f);
    case 6: {
      std::string s;
      for (const auto& v : *std::get<std::vector<std::string>*>(f)) s += (s.empty() ? "" : ",") + v;
      return s;
    }
    default: {
      std::string s;
      for (int v : *std::get<std::vector<int>*>(f)) s += (s.empty() ? "" : ",") + std::to_string(v);
      return s;
    }
  }
}

Status Parse(const OptionField& f, const std::string& key, const std::string& text) {
  switch (f.index()) {
    case 0: {
      ASSIGN_OR_RETURN(long long x, ParseInteger(key, text, INT32_MIN, INT32_MAX, "a 32-bit integer"));
      *std::get<int*>(f) = static_cast<int>(x);
      return Status::Ok();
    }
    case 1: {
      ASSIGN_OR_RETURN(long long x, ParseInteger(key, text, LLONG_MIN, LLONG_MAX, "an integer"));
      *std::get<int64_t*>(f) = x;
      return Status::Ok();
    }
    case 2: {
      ASSIGN_OR_RETURN(long long x, ParseInteger(key, text, 0, UINT32_MAX, "an unsigned 32-bit integer"));
      *std::get<uint32_t*>(f) = static_cast<uint32_t>(x);
      return Status::Ok();
    }
    case 3: {
      errno = 0;
      char* end = nullptr;
      const double x = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || errno != 0) return BadValue(key, text, "a number");
      *std::get<double*>(f) = x;
      return Status::Ok();
    }
    case 4:
      if (text == "true" || text == "1" || text == "yes" || text == "on") {
        *std::get<bool*>(f) = true;
      } else if (text == "false" || text == "0" || text == "no" || text == "off") {
        *std::get<bool*>(f) = false;
      } else {
        return BadValue(key, text, "true or false");
      }
      return Status::Ok();
    case 5:
      RETURN_IF_ERROR(CheckText(key, text));
      *std::get<std::string*>(f) = text;
      return Status::Ok();
    case 6: {
      RETURN_IF_ERROR(CheckText(key, text));
      *std::get<std::vector<std::string>*>(f) = SplitCommaList(text);
      return Status::Ok();
    }
    default: {
      std::vector<int> out;
      for (const std::string& item : SplitCommaList(text)) {
        ASSIGN_OR_RETURN(long long x, ParseInteger(key, item, INT32_MIN, INT32_MAX, "a 32-bit integer"));
        out.push_back(static_cast<int>(x));
      }
      *std::get<std::vector<int>*>(f) = std::move(out);
      return Status::Ok();
    }
  }
}

Status Set(const std::vector<BoundOption>& bound, const std::string& program, const std::string& key,
           const std::string& text) {
  const BoundOption* b = Find(bound, key);
  if (b == nullptr) return Unknown(program, key);
  return Parse(b->field, key, text);
}

Status ApplyYaml(const std::vector<BoundOption>& bound, const std::string& program, const std::string& yaml_text) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(std::string("configuration is not valid YAML: ") + e.what());
  }
  if (root.IsNull()) return Status::Ok();
  try {
    return LoadNode(bound, program, root, "");
  } catch (const YAML::Exception& e) {  // e.g. a key that is itself a map (found by fuzzing)
    return InvalidArgumentError(std::string("configuration: ") + e.what());
  }
}

nlohmann::json ToJson(const std::vector<BoundOption>& bound) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& b : bound) {
    const std::string& k = *b.key;
    std::visit([&](auto* p) { j[k] = *p; }, b.field);
  }
  return j;
}

Status FromJson(const std::vector<BoundOption>& bound, const std::string& program, const nlohmann::json& j) {
  if (!j.is_object()) return InvalidArgumentError("configuration JSON must be an object");
  auto scalar = [](const nlohmann::json& v, std::string* text) {
    if (v.is_string()) {
      *text = v.get<std::string>();
    } else if (v.is_boolean()) {
      *text = v.get<bool>() ? "true" : "false";
    } else if (v.is_number_float()) {
      *text = FormatDouble(v.get<double>());
    } else if (v.is_number_unsigned()) {
      *text = std::to_string(v.get<uint64_t>());
    } else if (v.is_number()) {
      *text = std::to_string(v.get<int64_t>());
    } else {
      return false;
    }
    return true;
  };
  for (const auto& [key, value] : j.items()) {
    std::string text;
    if (value.is_array()) {
      const BoundOption* b = Find(bound, key);
      if (b == nullptr) return Unknown(program, key);
      if (!IsList(b->field)) return InvalidArgumentError("configuration JSON: '" + key + "' must be a single value");
      for (const auto& item : value) {
        std::string t;
        if (!scalar(item, &t)) return InvalidArgumentError("configuration JSON: '" + key + "' must be a list of values");
        text += (text.empty() ? "" : ",") + t;
      }
    } else if (!scalar(value, &text)) {
      return InvalidArgumentError("configuration JSON: '" + key + "' must be a single value");
    }
    RETURN_IF_ERROR(Set(bound, program, key, text));
  }
  return Status::Ok();
}

std::string ToYaml(const std::vector<BoundOption>& bound) {
  std::ostringstream os;
  std::string section;
  for (const auto& b : bound) {
    const auto dot = b.key->find('.');
    const std::string s = b.key->substr(0, dot), name = b.key->substr(dot + 1);
    if (s != section) {
      os << s << ":\n";
      section = s;
    }
    std::string text;
    if (std::holds_alternative<std::string*>(b.field)) {
      text = YAML::Dump(YAML::Node(*std::get<std::string*>(b.field)));
      if (text.empty()) text = "\"\"";
    } else if (IsList(b.field)) {  // a flow sequence, each item quoted as YAML needs
      YAML::Node seq(YAML::NodeType::Sequence);
      if (std::holds_alternative<std::vector<std::string>*>(b.field)) {
        for (const auto& v : *std::get<std::vector<std::string>*>(b.field)) seq.push_back(v);
      } else {
        for (int v : *std::get<std::vector<int>*>(b.field)) seq.push_back(v);
      }
      YAML::Emitter e;
      e << YAML::Flow << seq;
      text = e.c_str();
    } else {
      text = Format(b.field);
    }
    os << "  " << name << ": " << text << "  # " << *b.description << "\n";
  }
  return os.str();
}

std::string Help(const std::vector<BoundOption>& defaults) {
  std::ostringstream os;
  os << "\nConfiguration keys (YAML file or --set key=value), with defaults:\n";
  for (const auto& b : defaults) {
    const std::string v = Format(b.field);
    os << "  " << *b.key << " = " << (v.empty() ? "\"\"" : v);
    if (!b.flag->empty()) os << "  (flag " << *b.flag << ")";
    os << "\n      " << *b.description << "\n";
  }
  return os.str();
}

std::string Markdown(const std::vector<BoundOption>& defaults) {
  auto cell = [](std::string t) {  // a '|' would end the table cell
    for (size_t i = 0; (i = t.find('|', i)) != std::string::npos; i += 2) t.replace(i, 1, "\\|");
    return t;
  };
  std::ostringstream os;
  os << "| key | flag | default | description |\n|---|---|---|---|\n";
  for (const auto& b : defaults) {
    std::string v = Format(b.field);
    if (IsList(b.field)) v = "[" + v + "]";
    os << "| `" << *b.key << "` | " << (b.flag->empty() ? "" : "`" + *b.flag + "`") << " | "
       << (v.empty() ? "empty" : "`" + cell(v) + "`") << " | " << cell(*b.description) << " |\n";
  }
  return os.str();
}

}  // namespace scat::options
