// SHA-256 digests (OpenSSL), as lowercase hex or raw 32 bytes.
#pragma once

#include <string>
#include <string_view>

namespace scat {

std::string Sha256Raw(std::string_view bytes);  // 32 bytes
std::string Sha256Hex(std::string_view bytes);  // 64 hex characters

}  // namespace scat
