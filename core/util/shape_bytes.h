// The byte size of a tensor shape read from an untrusted file header (.ckpt, .npy), with
// every multiplication checked: a shape whose product wraps round to a small number would
// otherwise pass a size check and reach an allocation with a huge shape (found for both
// readers on 2026-12-20, docs/hardening.md).
//
// Thread-safety: pure function.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace scat {

// prod(shape) * element_size, or nullopt when a dimension is negative or the element count
// or the byte count does not fit in 64 bits. An empty shape is a scalar: element_size.
inline std::optional<uint64_t> ShapeBytes(const std::vector<int64_t>& shape, uint64_t element_size) {
  int64_t numel = 1;
  for (int64_t d : shape) {
    if (d < 0 || __builtin_mul_overflow(numel, d, &numel)) return std::nullopt;
  }
  uint64_t bytes = 0;
  if (__builtin_mul_overflow(static_cast<uint64_t>(numel), element_size, &bytes)) return std::nullopt;
  return bytes;
}

}  // namespace scat
