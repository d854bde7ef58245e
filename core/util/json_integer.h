// Integers read from an untrusted JSON document (a checkpoint's header, a user's file).
// nlohmann's get<int>() of a float is a C++ float-to-integer conversion, undefined behaviour
// when the value does not fit (the checkpoint fuzzer found 1.87e29 and 8.44e117), so these
// take JSON integers only.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>

namespace scat {

// `v` as an integer when it is a JSON integer in [lo, hi]; nullopt for a float, a non-number
// or an integer outside the range.
std::optional<int64_t> JsonInteger(const nlohmann::json& v, int64_t lo, int64_t hi);

}  // namespace scat
