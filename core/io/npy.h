// NumPy .npy files (format 1.0/2.0/3.0, C order, little-endian) to and from tensors.
//
// Supported dtypes: float32, float64, uint8, int16, uint16 (read as int32), int32, int64.
// Thread-safety: free functions.
#pragma once

#include <torch/types.h>

#include <string>

#include "core/util/status.h"

namespace scat {

// Serialises a CPU or device tensor (copied to CPU, made contiguous).
StatusOr<std::string> EncodeNpy(const torch::Tensor& t);
StatusOr<torch::Tensor> DecodeNpy(const std::string& bytes);

// Writes atomically.
Status WriteNpy(const std::string& path, const torch::Tensor& t);
StatusOr<torch::Tensor> ReadNpy(const std::string& path);

}  // namespace scat
