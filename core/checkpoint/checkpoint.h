// The .ckpt file: one self-describing file holding named tensors and their metadata.
//
// Layout (all integers little-endian):
//   "SCATCKPT"                        8 bytes magic
//   u32 container version (1)         4
//   u32 reserved (0)                  4
//   u64 header length N               8
//   header: N bytes of JSON           {"metadata": {...}, "tensors": [{name, dtype, shape,
//                                      offset, nbytes}, ...]}
//   zero padding to a 64-byte boundary
//   payload: tensors, each 64-byte aligned, offsets relative to the payload start
//   "SCATSUM1" + 32-byte SHA-256 of every byte before it
//
// Errors when reading: DATA_LOSS for a truncated or corrupted file or a checksum mismatch,
// UNIMPLEMENTED for an unknown container or metadata version, INVALID_ARGUMENT for a file
// that is not a checkpoint. Writing is atomic (temp file + fsync + rename).
//
// Thread-safety: free functions; a Checkpoint value is not synchronised.
#pragma once

#include <string>

#include "core/checkpoint/metadata.h"
#include "core/checkpoint/named_tensors.h"
#include "core/io/env.h"
#include "core/util/status.h"

namespace scat {

inline constexpr uint32_t kCheckpointContainerVersion = 1;

struct Checkpoint {
  CheckpointMetadata metadata;
  // Tensor names are prefixed by their owner: "depth.", "pose.", "train." (optimiser state).
  NamedTensors tensors;
};

// Serialises; fills metadata.created_at (when empty) and metadata.weights_sha256.
StatusOr<std::string> EncodeCheckpoint(const Checkpoint& ckpt);
StatusOr<Checkpoint> DecodeCheckpoint(const std::string& bytes);

// Atomic (WriteFileAtomic): on any failure the file at `path` stays as it was.
Status WriteCheckpoint(const std::string& path, const Checkpoint& ckpt, Env* env = Env::Default());
// Read through `env` (tests: a file that vanishes or changes while it is read).
StatusOr<Checkpoint> ReadCheckpoint(const std::string& path, Env* env = Env::Default());

// Metadata alone (still verifies the checksum).
StatusOr<CheckpointMetadata> ReadCheckpointMetadata(const std::string& path);

}  // namespace scat
