// WriteTorchSave / EncodeTorchSave: a protocol-2 pickle of the shape Python's torch.save
// gives a state dict, in LibTorch's zip container. See torch_save.h.
#include "core/checkpoint/torch_save.h"

#include <caffe2/serialize/inline_container.h>

#include <cmath>
#include <cstring>
#include <set>

#include "core/checkpoint/pickle.h"
#include "core/io/file.h"

namespace scat {
namespace {

using torch_save_internal::StorageName;
namespace op = torch_save_internal::op;

constexpr size_t kBatch = 1000;  // items per SETITEMS, as Python's pickler

class Pickler {
 public:
  Pickler() { Op(op::kProto); Op(2); }

  void Op(uint8_t code) { out_ += static_cast<char>(code); }

  void Raw(uint64_t v, int n) {  // little-endian
    for (int k = 0; k < n; ++k) out_ += static_cast<char>((v >> (8 * k)) & 0xff);
  }

  void Int(int64_t v) {  // the encoding Python's pickler picks
    if (v >= 0 && v < 0x100) {
      Op(op::kBinInt1); Raw(v, 1);
    } else if (v >= 0 && v < 0x10000) {
      Op(op::kBinInt2); Raw(v, 2);
    } else if (v >= INT32_MIN && v <= INT32_MAX) {
      Op(op::kBinInt); Raw(static_cast<uint32_t>(v), 4);
    } else {
      int n = 1;  // fewest two's-complement bytes that hold v
      while (n < 8 && !(v >= -(int64_t{1} << (8 * n - 1)) && v < (int64_t{1} << (8 * n - 1)))) ++n;
      Op(op::kLong1); Raw(n, 1); Raw(static_cast<uint64_t>(v), n);
    }
  }

  void Float(double v) {  // big-endian IEEE double
    uint64_t bits = 0;
    std::memcpy(&bits, &v, 8);
    Op(op::kBinFloat);
    for (int k = 7; k >= 0; --k) out_ += static_cast<char>((bits >> (8 * k)) & 0xff);
  }

  void Str(const std::string& s) {
    Op(op::kBinUnicode); Raw(s.size(), 4);
    out_ += s;
  }

  // GLOBAL, memoized the first time and fetched with BINGET after, like Python's pickler.
  void Global(const std::string& module, const std::string& name) {
    std::string key = module + "\n" + name + "\n";
    auto it = memo_.find(key);
    if (it != memo_.end()) {
      Get(it->second);
      return;
    }
    Op(op::kGlobal);
    out_ += key;
    uint32_t idx = static_cast<uint32_t>(memo_.size());
    memo_[key] = idx;
    if (idx < 0x100) {
      Op(op::kBinPut); Raw(idx, 1);
    } else {
      Op(op::kLongBinPut); Raw(idx, 4);
    }
  }

  void IntTuple(c10::IntArrayRef v) {
    Op(op::kMark);
    for (int64_t x : v) Int(x);
    Op(op::kTuple);
  }

  std::string Finish() {
    Op(op::kStop);
    return std::move(out_);
  }

 private:
  void Get(uint32_t idx) {
    if (idx < 0x100) {
      Op(op::kBinGet); Raw(idx, 1);
    } else {
      Op(op::kLongBinGet); Raw(idx, 4);
    }
  }

  std::string out_;
  std::map<std::string, uint32_t> memo_;
};

}  // namespace

StatusOr<std::string> EncodeTorchSave(const TorchSaveFile& file) {
  try {
    std::set<std::string> names;
    std::vector<torch::Tensor> storages;  // storage i is record data/<i>
    Pickler p;
    p.Global("collections", "OrderedDict");
    p.Op(op::kEmptyTuple);
    p.Op(op::kReduce);
    size_t n_items = 0;
    auto item_start = [&] {
      if (n_items % kBatch == 0) {
        if (n_items > 0) p.Op(op::kSetItems);
        p.Op(op::kMark);
      }
      ++n_items;
    };
    for (const auto& [name, tensor] : file.tensors) {
      if (!names.insert(name).second) return InvalidArgumentError("torch_save: repeated name '" + name + "'");
      if (!tensor.defined()) return InvalidArgumentError("torch_save: tensor '" + name + "' is undefined");
      if (tensor.layout() != torch::kStrided)
        return InvalidArgumentError("torch_save: tensor '" + name + "' is not a dense (strided) tensor");
      const char* storage_name = StorageName(tensor.scalar_type());
      if (storage_name == nullptr)
        return InvalidArgumentError("torch_save: tensor '" + name + "' has unsupported dtype " +
                                    c10::toString(tensor.scalar_type()));
      torch::Tensor t = tensor.detach().to(torch::kCPU).resolve_conj().resolve_neg().contiguous();
      std::string key = std::to_string(storages.size());
      storages.push_back(t);
      item_start();
      p.Str(name);
      p.Global("torch._utils", "_rebuild_tensor_v2");
      p.Op(op::kMark);
      p.Op(op::kMark);  // persistent id
      p.Str("storage");
      p.Global("torch", storage_name);
      p.Str(key);
      p.Str("cpu");
      p.Int(t.numel());
      p.Op(op::kTuple);
      p.Op(op::kBinPersId);
      p.Int(0);  // storage_offset
      p.IntTuple(t.sizes());
      p.IntTuple(t.strides());
      p.Op(op::kNewFalse);  // requires_grad
      p.Global("collections", "OrderedDict");  // backward_hooks
      p.Op(op::kEmptyTuple);
      p.Op(op::kReduce);
      p.Op(op::kTuple);
      p.Op(op::kReduce);
    }
    for (const auto& [name, value] : file.scalars) {
      if (!names.insert(name).second) return InvalidArgumentError("torch_save: repeated name '" + name + "'");
      item_start();
      p.Str(name);
      if (std::isfinite(value) && value == std::trunc(value) && std::fabs(value) < 9.2e18) {
        p.Int(static_cast<int64_t>(value));
      } else {
        p.Float(value);
      }
    }
    if (n_items > 0) p.Op(op::kSetItems);
    std::string pkl = p.Finish();

    std::string zip;
    caffe2::serialize::PyTorchStreamWriter writer([&zip](const void* data, size_t n) {
      zip.append(static_cast<const char*>(data), n);
      return n;
    });
    writer.writeRecord("data.pkl", pkl.data(), pkl.size());
    writer.writeRecord("byteorder", "little", 6);
    for (size_t i = 0; i < storages.size(); ++i) {
      const torch::Tensor& t = storages[i];
      writer.writeRecord("data/" + std::to_string(i), t.numel() ? t.data_ptr() : nullptr, t.nbytes());
    }
    writer.writeEndOfFile();
    return zip;
  } catch (const c10::Error& e) {
    return InternalError(std::string("torch_save: ") + e.what_without_backtrace());
  } catch (const std::exception& e) {
    return InternalError(std::string("torch_save: ") + e.what());
  }
}

Status WriteTorchSave(const std::string& path, const TorchSaveFile& file) {
  ASSIGN_OR_RETURN(std::string bytes, EncodeTorchSave(file));
  return WriteFileAtomic(path, bytes);
}

}  // namespace scat
