// Inference precision of the depth network's fast path (InferenceDepthNet).
//
//   fp32  float32 everywhere (the default: every CPU, the reference numbers)
//   bf16  weights and activations in bfloat16, through LibTorch's oneDNN convolutions; only
//         where the CPU has native bfloat16 arithmetic (AVX-512 BF16 or AMX-BF16, detected
//         at run time: machines of one kind differ). Disparities come back as float32.
//   auto  bf16 where the CPU has it, else fp32
//
// Thread-safety: pure functions (the CPU is probed once).
#pragma once

#include <string>

#include "core/util/status.h"

namespace scat {

enum class Precision { kFloat32, kBFloat16 };

// "fp32" | "bf16" | "auto". INVALID_ARGUMENT for another word; FAILED_PRECONDITION for
// "bf16" on a CPU without native bfloat16 (the message names the missing instructions).
StatusOr<Precision> ParsePrecision(const std::string& name);

// "fp32" | "bf16".
std::string PrecisionName(Precision p);

// Whether this CPU has native bfloat16 arithmetic (avx512_bf16 or amx_bf16).
bool CpuHasNativeBf16();

}  // namespace scat
