#include "core/util/json_integer.h"

namespace scat {

std::optional<int64_t> JsonInteger(const nlohmann::json& v, int64_t lo, int64_t hi) {
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    if (hi < 0 || u > static_cast<uint64_t>(hi)) return std::nullopt;
    const auto i = static_cast<int64_t>(u);
    return i < lo ? std::nullopt : std::optional<int64_t>(i);
  }
  if (v.is_number_integer()) {
    const int64_t i = v.get<int64_t>();
    return i < lo || i > hi ? std::nullopt : std::optional<int64_t>(i);
  }
  return std::nullopt;
}

}  // namespace scat
