// OptionTable: the one table of a program's options (scat-train's TrainConfig, scat-serve's
// ServerOptions). Each option has a dotted key (`train.batch_size`, `server.port`), an optional
// command-line flag (`--port`), a description and the field of the options struct it sets;
// its type and default come from the field and a default-constructed struct. Everything a
// user sees of the options comes from the table:
//   - YAML files, nested (`train: {batch_size: 4}`) or dotted (`train.batch_size: 4`);
//   - `--set key=value` overrides and the program's flags (text, parsed by the field's type);
//   - `--help` (Help) and `--print-config` (ToYaml: every option with its description as a
//     comment; it loads back to the same options);
//   - JSON (ToJson / FromJson: a checkpoint's stored configuration);
//   - the options table of the docs (Markdown; a test keeps the docs equal to it).
// Errors name the key and the value: INVALID_ARGUMENT "unknown option 'k' (<program> --help
// lists them)", "option 'k': 'v' is not an integer", "... is not printable UTF-8 text".
//
// Thread-safety: a table is immutable after construction; its functions only touch the
// options struct they are given.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "core/util/status.h"

namespace scat {

// A pointer to one option's field.
using OptionField = std::variant<int*, int64_t*, uint32_t*, double*, bool*, std::string*, std::vector<std::string>*,
                                 std::vector<int>*>;

enum class OptionType { kInt, kDouble, kBool, kString, kStringList, kIntList };

struct OptionInfo {
  std::string key;
  OptionType type;
  std::string description;
  std::string default_value;  // as text ("" for an empty string, "a,b" for lists)
  std::string flag;           // e.g. "--port"; empty when the option has none
};

// One option bound to one options struct: the non-template core of OptionTable.
struct BoundOption {
  const std::string* key;
  const std::string* flag;
  const std::string* description;
  OptionField field;
};

namespace options {
OptionType TypeOf(const OptionField& f);
// The field's value as text (the shortest decimal that reads back for doubles; lists "a,b").
std::string Format(const OptionField& f);
// Parses `text` into the field. Lists: comma-separated ("fog, snow"; "" = empty list).
Status Parse(const OptionField& f, const std::string& key, const std::string& text);
Status Set(const std::vector<BoundOption>& bound, const std::string& program, const std::string& key,
           const std::string& text);
Status ApplyYaml(const std::vector<BoundOption>& bound, const std::string& program, const std::string& yaml_text);
nlohmann::json ToJson(const std::vector<BoundOption>& bound);
Status FromJson(const std::vector<BoundOption>& bound, const std::string& program, const nlohmann::json& j);
std::string ToYaml(const std::vector<BoundOption>& bound);
std::string Help(const std::vector<BoundOption>& defaults);
std::string Markdown(const std::vector<BoundOption>& defaults);
}  // namespace options

template <typename Options>
class OptionTable {
 public:
  struct Option {
    std::string key;
    std::string description;
    std::function<OptionField(Options&)> field;
    std::string flag;
  };

  // An option stored in a member of Options.
  template <typename T>
  static Option Field(std::string key, T Options::*member, std::string description, std::string flag = "") {
    return {std::move(key), std::move(description), [member](Options& o) -> OptionField { return &(o.*member); },
            std::move(flag)};
  }
  // An option stored anywhere inside Options (a nested struct's member).
  static Option At(std::string key, std::function<OptionField(Options&)> field, std::string description,
                   std::string flag = "") {
    return {std::move(key), std::move(description), std::move(field), std::move(flag)};
  }

  // `program` names the binary in error messages ("scat-serve").
  OptionTable(std::string program, std::vector<Option> options) : program_(std::move(program)), options_(std::move(options)) {
    Options defaults;
    for (const auto& b : Bind(defaults))
      info_.push_back({*b.key, options::TypeOf(b.field), *b.description, options::Format(b.field), *b.flag});
  }

  const std::vector<Option>& options() const { return options_; }
  // Every option with its type and default, in table order.
  const std::vector<OptionInfo>& Info() const { return info_; }

  Status Set(Options* o, const std::string& key, const std::string& text) const {
    return options::Set(Bind(*o), program_, key, text);
  }
  // "key=value".
  Status ApplyOverride(Options* o, const std::string& assignment) const {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
      return InvalidArgumentError("override '" + assignment + "' is not key=value");
    return Set(o, assignment.substr(0, eq), assignment.substr(eq + 1));
  }
  // Keys the text does not mention keep their values.
  Status ApplyYaml(Options* o, const std::string& yaml_text) const { return options::ApplyYaml(Bind(*o), program_, yaml_text); }
  nlohmann::json ToJson(const Options& o) const {
    Options copy = o;
    return options::ToJson(Bind(copy));
  }
  // Keys the object does not hold keep their values; unknown keys are refused.
  Status FromJson(Options* o, const nlohmann::json& j) const { return options::FromJson(Bind(*o), program_, j); }
  std::string ToYaml(const Options& o) const {
    Options copy = o;
    return options::ToYaml(Bind(copy));
  }
  std::string Help() const {
    Options defaults;
    return options::Help(Bind(defaults));
  }
  std::string Markdown() const {
    Options defaults;
    return options::Markdown(Bind(defaults));
  }

 private:
  std::vector<BoundOption> Bind(Options& o) const {
    std::vector<BoundOption> out;
    out.reserve(options_.size());
    for (const auto& opt : options_) out.push_back({&opt.key, &opt.flag, &opt.description, opt.field(o)});
    return out;
  }

  std::string program_;
  std::vector<Option> options_;
  std::vector<OptionInfo> info_;
};

}  // namespace scat
