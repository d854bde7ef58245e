// Reader and writer for PyTorch `torch.save` files in the zip format (the default since
// PyTorch 1.6), limited to what a state dict needs: a top-level dict or
// collections.OrderedDict of tensors, plus plain int/float/bool entries (Monodepth2's
// encoder.pth holds `height`, `width`, `use_stereo` beside the weights).
//
// LibTorch 1.13's torch::pickle_load cannot read an OrderedDict, so this has its own small
// pickle interpreter (protocol 2 and the few protocol 4 opcodes Python may emit) and uses
// LibTorch's PyTorchStreamReader / PyTorchStreamWriter only for the zip container.
//
// Reading: tensors come back contiguous, on CPU, owning their memory (never aliasing one
// another even when the file shares a storage between them), with requires_grad false.
// Top-level entries that are neither tensors nor int/float/bool (strings, None, nested dicts)
// are skipped, as is the OrderedDict's `_metadata` attribute. Non-string keys are skipped.
// Storage locations ('cuda:0' ...) are ignored: everything is loaded onto the CPU.
//
// Writing: the output is the shape Python's torch.save gives a state dict (OrderedDict via
// REDUCE + SETITEMS, tensors via torch._utils._rebuild_tensor_v2 + BINPERSID storages), so
// torch.load reads it back, also with weights_only=True. Names must be UTF-8.
//
// Thread-safety: free functions without shared state; safe to call concurrently.
#pragma once

#include <torch/types.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/checkpoint/named_tensors.h"
#include "core/util/status.h"

namespace scat {


struct TorchSaveFile {
  NamedTensors tensors;                   // top-level entries that are tensors, in file order
  std::map<std::string, double> scalars;  // top-level int/float/bool entries (e.g. height 192, width 640, use_stereo 0)
};

// Reads a torch.save zip file whose top level is a dict or collections.OrderedDict.
// NOT_FOUND missing file; INVALID_ARGUMENT for the legacy (non-zip) torch.save format, with a
// message that says how to re-save it; DATA_LOSS for a truncated / corrupt zip or pickle;
// UNIMPLEMENTED for pickle opcodes or globals outside the supported subset (says which).
StatusOr<TorchSaveFile> ReadTorchSave(const std::string& path);
StatusOr<TorchSaveFile> DecodeTorchSave(const std::string& bytes);  // same, from memory

// Writes a file that python's torch.load reads back as an OrderedDict (tensors first in
// order, then scalars, as ints when integral). Tensors are written contiguous, on CPU, with
// their dtype (float32/64/16, bfloat16, int64/32/16/8, uint8, bool, complex64/128).
// INVALID_ARGUMENT for an undefined or non-strided tensor, another dtype, or a repeated name.
Status WriteTorchSave(const std::string& path, const TorchSaveFile& file);
StatusOr<std::string> EncodeTorchSave(const TorchSaveFile& file);

}  // namespace scat
