// Text checks for values that go into files other tools read back (YAML configs, JSON
// metadata): a string option must be valid UTF-8 without control characters, or its stored
// form would not load back as the same value (found by the train_config fuzz target).
//
// Thread-safety: pure functions.
#pragma once

#include <string_view>

namespace scat {

// Well-formed UTF-8 (no overlong forms, no surrogates, at most U+10FFFF) with no C0 control
// character (U+0000-U+001F) and no DEL (U+007F).
bool IsPrintableUtf8(std::string_view text);

}  // namespace scat
