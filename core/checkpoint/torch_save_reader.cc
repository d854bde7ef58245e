// ReadTorchSave / DecodeTorchSave: a minimal pickle interpreter over LibTorch's zip reader.
// See torch_save.h for what is supported.
#include "core/checkpoint/torch_save.h"

#include <caffe2/serialize/inline_container.h>
#include <caffe2/serialize/read_adapter_interface.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <unordered_map>

#include "core/checkpoint/pickle.h"
#include "core/io/file.h"

namespace scat {
namespace {

using torch_save_internal::StorageDtype;
namespace op = torch_save_internal::op;

constexpr int kMaxDepth = 256;  // nesting of containers; deeper is refused, not recursed

enum class Kind { kNone, kBool, kInt, kFloat, kStr, kBytes, kTuple, kList, kDict, kGlobal, kStorage, kTensor };

const char* KindName(Kind k) {
  static const char* const kNames[] = {"None",  "bool", "int",  "float",  "str",     "bytes",
                                       "tuple", "list", "dict", "global", "storage", "tensor"};
  return kNames[static_cast<int>(k)];
}

struct PyObj;
using Ref = std::shared_ptr<PyObj>;

struct PyObj {
  explicit PyObj(Kind k) : kind(k) {}
  Kind kind;
  int depth = 0;
  int64_t i = 0;     // bool, int
  double f = 0;      // float
  std::string s;     // str, bytes; global: "module.name"
  std::vector<Ref> items;                       // tuple, list
  std::vector<std::pair<Ref, Ref>> entries;     // dict, in insertion order
  std::unordered_map<std::string, size_t> index;  // dict: str/int key -> entries index
  torch::Tensor tensor;                         // storage (flat, 1-D), tensor
};

Ref Make(Kind k) { return std::make_shared<PyObj>(k); }

// A ReadAdapterInterface over caller-owned bytes that never reads past the end.
class BytesAdapter final : public caffe2::serialize::ReadAdapterInterface {
 public:
  explicit BytesAdapter(const std::string& bytes) : bytes_(bytes) {}
  size_t size() const override { return bytes_.size(); }
  size_t read(uint64_t pos, void* buf, size_t n, const char* /*what*/) const override {
    if (pos >= bytes_.size()) return 0;
    n = std::min<uint64_t>(n, bytes_.size() - pos);
    std::memcpy(buf, bytes_.data() + pos, n);
    return n;
  }

 private:
  const std::string& bytes_;
};

class Unpickler {
 public:
  Unpickler(const std::string& data, caffe2::serialize::PyTorchStreamReader* zip) : data_(data), zip_(zip) {}

  StatusOr<Ref> Run() {
    while (true) {
      if (pos_ >= data_.size()) return DataLossError("pickle truncated at offset " + std::to_string(pos_));
      size_t at = pos_;
      uint8_t code = static_cast<uint8_t>(data_[pos_++]);
      if (code == op::kStop) {
        if (stack_.empty()) return DataLossError("pickle: STOP with an empty stack");
        return stack_.back();
      }
      Status s = Step(code);
      if (!s.ok()) return Status(s.code(), "pickle offset " + std::to_string(at) + ": " + s.message());
    }
  }

 private:
  Status Need(size_t n) {
    if (data_.size() - pos_ < n) return DataLossError("pickle truncated");
    return Status::Ok();
  }
  uint64_t LE(size_t n) {  // REQUIRES: Need(n)
    uint64_t v = 0;
    for (size_t k = 0; k < n; ++k) v |= static_cast<uint64_t>(static_cast<uint8_t>(data_[pos_ + k])) << (8 * k);
    pos_ += n;
    return v;
  }
  Status ReadLine(std::string* out) {
    size_t end = data_.find('\n', pos_);
    if (end == std::string::npos) return DataLossError("pickle truncated in GLOBAL");
    *out = data_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return Status::Ok();
  }
  Status Pop(Ref* out) {
    if (stack_.size() <= Floor()) return DataLossError("pickle stack underflow");
    *out = std::move(stack_.back());
    stack_.pop_back();
    return Status::Ok();
  }
  size_t Floor() const { return marks_.empty() ? 0 : marks_.back(); }
  Status Top(Ref* out) {
    if (stack_.size() <= Floor()) return DataLossError("pickle stack underflow");
    *out = stack_.back();
    return Status::Ok();
  }
  // Moves the items above the latest MARK into *out and drops the mark.
  Status PopToMark(std::vector<Ref>* out) {
    if (marks_.empty()) return DataLossError("pickle: no MARK on the stack");
    size_t m = marks_.back();
    marks_.pop_back();
    out->assign(std::make_move_iterator(stack_.begin() + m), std::make_move_iterator(stack_.end()));
    stack_.resize(m);
    return Status::Ok();
  }
  Status Push(Ref r) {
    stack_.push_back(std::move(r));
    return Status::Ok();
  }
  Status Adopt(PyObj* parent, const Ref& child) {
    parent->depth = std::max(parent->depth, child->depth + 1);
    if (parent->depth > kMaxDepth) return DataLossError("pickle nesting deeper than " + std::to_string(kMaxDepth));
    return Status::Ok();
  }
  Status PushSeq(Kind kind, std::vector<Ref> items) {
    Ref r = Make(kind);
    for (const Ref& c : items) RETURN_IF_ERROR(Adopt(r.get(), c));
    r->items = std::move(items);
    return Push(std::move(r));
  }
  Status PushStr(Kind kind, size_t len) {
    RETURN_IF_ERROR(Need(len));
    Ref r = Make(kind);
    r->s = data_.substr(pos_, len);
    pos_ += len;
    return Push(std::move(r));
  }
  Status PushInt(int64_t v, Kind kind = Kind::kInt) {
    Ref r = Make(kind);
    r->i = v;
    return Push(std::move(r));
  }
  Status PushLong(size_t n) {
    RETURN_IF_ERROR(Need(n));
    if (n > 8) return UnimplementedError("integer wider than 64 bits");
    uint64_t v = LE(n);
    if (n > 0 && n < 8 && (v >> (8 * n - 1)) & 1) v |= ~uint64_t{0} << (8 * n);  // sign-extend
    return PushInt(static_cast<int64_t>(v));
  }
  Status Memo(uint64_t idx) {
    Ref top;
    RETURN_IF_ERROR(Top(&top));
    memo_[idx] = top;
    return Status::Ok();
  }
  Status Get(uint64_t idx) {
    auto it = memo_.find(idx);
    if (it == memo_.end()) return DataLossError("memo key " + std::to_string(idx) + " not set");
    return Push(it->second);
  }
  Status SetItem(PyObj* dict, Ref key, Ref value) {
    if (dict->kind != Kind::kDict) return DataLossError(std::string("SETITEM on a ") + KindName(dict->kind));
    RETURN_IF_ERROR(Adopt(dict, key));
    RETURN_IF_ERROR(Adopt(dict, value));
    std::string k;
    if (key->kind == Kind::kStr) k = "s" + key->s;
    if (key->kind == Kind::kInt || key->kind == Kind::kBool) k = "i" + std::to_string(key->i);
    if (!k.empty()) {
      auto [it, inserted] = dict->index.emplace(k, dict->entries.size());
      if (!inserted) {
        dict->entries[it->second].second = std::move(value);
        return Status::Ok();
      }
    }
    dict->entries.emplace_back(std::move(key), std::move(value));
    return Status::Ok();
  }
  Status Global(const std::string& module, const std::string& name) {
    bool ok = (module == "collections" && name == "OrderedDict") ||
              (module == "torch._utils" &&
               (name == "_rebuild_tensor_v2" || name == "_rebuild_tensor" || name == "_rebuild_parameter")) ||
              (module == "torch" && StorageDtype(name).has_value());
    if (!ok) return UnimplementedError("unsupported pickle global '" + module + "." + name + "'");
    Ref r = Make(Kind::kGlobal);
    r->s = module + "." + name;
    return Push(std::move(r));
  }

  static Status GetInt(const Ref& r, const char* what, int64_t* out) {
    if (r->kind != Kind::kInt && r->kind != Kind::kBool)
      return DataLossError(std::string(what) + " is a " + KindName(r->kind) + ", expected int");
    *out = r->i;
    return Status::Ok();
  }
  static Status GetInts(const Ref& r, const char* what, std::vector<int64_t>* out) {
    if (r->kind != Kind::kTuple && r->kind != Kind::kList)
      return DataLossError(std::string(what) + " is a " + KindName(r->kind) + ", expected a tuple");
    out->resize(r->items.size());
    for (size_t k = 0; k < r->items.size(); ++k) RETURN_IF_ERROR(GetInt(r->items[k], what, &(*out)[k]));
    return Status::Ok();
  }

  // ('storage', torch.XStorage, key, location, numel) -> the storage, loaded from data/<key>.
  StatusOr<Ref> PersistentLoad(const Ref& pid) {
    const std::vector<Ref>& t = pid->items;
    if (pid->kind != Kind::kTuple || t.size() != 5 || t[0]->kind != Kind::kStr || t[0]->s != "storage" ||
        t[1]->kind != Kind::kGlobal || t[2]->kind != Kind::kStr || t[4]->kind != Kind::kInt)
      return UnimplementedError("persistent id is not ('storage', torch.<T>Storage, key, location, numel)");
    std::optional<c10::ScalarType> dtype;
    if (t[1]->s.rfind("torch.", 0) == 0) dtype = StorageDtype(t[1]->s.substr(6));
    if (!dtype) return UnimplementedError("storage type '" + t[1]->s + "'");
    const std::string& key = t[2]->s;
    auto it = storages_.find(key);
    if (it != storages_.end()) {
      if (it->second->tensor.scalar_type() != *dtype) return DataLossError("storage " + key + " used with two dtypes");
      return it->second;
    }
    std::string record = "data/" + key;
    if (!zip_->hasRecord(record)) return DataLossError("missing storage record " + record);
    auto [ptr, size] = zip_->getRecord(record);
    int64_t numel = t[4]->i;
    size_t elem = c10::elementSize(*dtype);
    if (numel < 0 || static_cast<uint64_t>(numel) > size / elem)
      return DataLossError("storage record " + record + " has " + std::to_string(size) + " bytes, too few for " +
                           std::to_string(numel) + " elements of " + c10::toString(*dtype));
    Ref r = Make(Kind::kStorage);
    r->tensor = torch::empty({numel}, torch::TensorOptions().dtype(*dtype));
    if (numel > 0) std::memcpy(r->tensor.data_ptr(), ptr.get(), numel * elem);
    storages_[key] = r;
    return r;
  }

  static StatusOr<Ref> RebuildTensor(const std::vector<Ref>& args) {
    if (args[0]->kind != Kind::kStorage) return DataLossError("tensor storage is not a persistent storage");
    const torch::Tensor& flat = args[0]->tensor;
    int64_t offset = 0;
    std::vector<int64_t> size, stride;
    RETURN_IF_ERROR(GetInt(args[1], "storage_offset", &offset));
    RETURN_IF_ERROR(GetInts(args[2], "size", &size));
    RETURN_IF_ERROR(GetInts(args[3], "stride", &stride));
    if (size.size() != stride.size()) return DataLossError("tensor size and stride differ in length");
    bool empty = false;
    int64_t last = offset;  // highest element index the view touches
    for (size_t d = 0; d < size.size(); ++d) {
      if (size[d] < 0 || stride[d] < 0) return DataLossError("negative tensor size or stride");
      empty |= size[d] == 0;
      int64_t step;
      if (!empty && (__builtin_mul_overflow(size[d] - 1, stride[d], &step) || __builtin_add_overflow(last, step, &last)))
        return DataLossError("tensor extent overflows");
    }
    Ref r = Make(Kind::kTensor);
    if (empty) {
      r->tensor = torch::empty(size, flat.options());
    } else {
      if (offset < 0 || last >= flat.numel())
        return DataLossError("tensor view reaches past its storage of " + std::to_string(flat.numel()) + " elements");
      r->tensor = flat.as_strided(size, stride, offset).clone(at::MemoryFormat::Contiguous);
    }
    return r;
  }

  StatusOr<Ref> Call(const std::string& fn, const Ref& args) {
    if (args->kind != Kind::kTuple) return DataLossError("REDUCE arguments are not a tuple");
    const std::vector<Ref>& a = args->items;
    if (fn == "collections.OrderedDict") {
      if (!a.empty()) return UnimplementedError("collections.OrderedDict with constructor arguments");
      return Make(Kind::kDict);
    }
    if (fn == "torch._utils._rebuild_tensor_v2" || fn == "torch._utils._rebuild_tensor") {
      size_t lo = fn == "torch._utils._rebuild_tensor" ? 4 : 6;
      if (a.size() < lo || a.size() > 7) return DataLossError(fn + " with " + std::to_string(a.size()) + " arguments");
      return RebuildTensor(a);
    }
    if (fn == "torch._utils._rebuild_parameter") {
      if (a.size() != 3 || a[0]->kind != Kind::kTensor) return DataLossError("bad _rebuild_parameter arguments");
      return a[0];
    }
    return UnimplementedError("calling pickle global '" + fn + "'");
  }

  Status Step(uint8_t code) {
    Ref a, b, c;
    std::vector<Ref> items;
    switch (code) {
      case op::kProto:
        RETURN_IF_ERROR(Need(1));
        if (static_cast<uint8_t>(data_[pos_]) > 5) return UnimplementedError("pickle protocol > 5");
        ++pos_;
        return Status::Ok();
      case op::kFrame:
        RETURN_IF_ERROR(Need(8));
        pos_ += 8;
        return Status::Ok();
      case op::kGlobal: {
        std::string module, name;
        RETURN_IF_ERROR(ReadLine(&module));
        RETURN_IF_ERROR(ReadLine(&name));
        return Global(module, name);
      }
      case op::kStackGlobal:
        RETURN_IF_ERROR(Pop(&b));
        RETURN_IF_ERROR(Pop(&a));
        if (a->kind != Kind::kStr || b->kind != Kind::kStr) return DataLossError("STACK_GLOBAL needs two str");
        return Global(a->s, b->s);
      case op::kBinPut: RETURN_IF_ERROR(Need(1)); return Memo(LE(1));
      case op::kLongBinPut: RETURN_IF_ERROR(Need(4)); return Memo(LE(4));
      case op::kMemoize: return Memo(memo_.size());
      case op::kBinGet: RETURN_IF_ERROR(Need(1)); return Get(LE(1));
      case op::kLongBinGet: RETURN_IF_ERROR(Need(4)); return Get(LE(4));
      case op::kMark: marks_.push_back(stack_.size()); return Status::Ok();
      case op::kPop: return Pop(&a);
      case op::kPopMark: return PopToMark(&items);
      case op::kDup: RETURN_IF_ERROR(Top(&a)); return Push(a);
      case op::kNone: return Push(Make(Kind::kNone));
      case op::kNewTrue: return PushInt(1, Kind::kBool);
      case op::kNewFalse: return PushInt(0, Kind::kBool);
      case op::kBinInt: RETURN_IF_ERROR(Need(4)); return PushInt(static_cast<int32_t>(LE(4)));
      case op::kBinInt1: RETURN_IF_ERROR(Need(1)); return PushInt(LE(1));
      case op::kBinInt2: RETURN_IF_ERROR(Need(2)); return PushInt(LE(2));
      case op::kLong1: RETURN_IF_ERROR(Need(1)); return PushLong(LE(1));
      case op::kLong4: RETURN_IF_ERROR(Need(4)); return PushLong(LE(4));
      case op::kBinFloat: {
        RETURN_IF_ERROR(Need(8));
        uint64_t bits = 0;
        for (int k = 0; k < 8; ++k) bits = (bits << 8) | static_cast<uint8_t>(data_[pos_++]);  // big-endian
        Ref r = Make(Kind::kFloat);
        std::memcpy(&r->f, &bits, 8);
        return Push(std::move(r));
      }
      case op::kBinUnicode: case op::kBinString: RETURN_IF_ERROR(Need(4)); return PushStr(Kind::kStr, LE(4));
      case op::kShortBinUnicode: case op::kShortBinString: RETURN_IF_ERROR(Need(1)); return PushStr(Kind::kStr, LE(1));
      case op::kBinUnicode8: RETURN_IF_ERROR(Need(8)); return PushStr(Kind::kStr, LE(8));
      case op::kBinBytes: RETURN_IF_ERROR(Need(4)); return PushStr(Kind::kBytes, LE(4));
      case op::kShortBinBytes: RETURN_IF_ERROR(Need(1)); return PushStr(Kind::kBytes, LE(1));
      case op::kEmptyDict: return Push(Make(Kind::kDict));
      case op::kEmptyList: return Push(Make(Kind::kList));
      case op::kEmptyTuple: return Push(Make(Kind::kTuple));
      case op::kTuple: RETURN_IF_ERROR(PopToMark(&items)); return PushSeq(Kind::kTuple, std::move(items));
      case op::kList: RETURN_IF_ERROR(PopToMark(&items)); return PushSeq(Kind::kList, std::move(items));
      case op::kTuple1: case op::kTuple2: case op::kTuple3: {
        items.resize(code - op::kTuple1 + 1);
        for (size_t k = items.size(); k-- > 0;) RETURN_IF_ERROR(Pop(&items[k]));
        return PushSeq(Kind::kTuple, std::move(items));
      }
      case op::kDict: {
        RETURN_IF_ERROR(PopToMark(&items));
        if (items.size() % 2) return DataLossError("DICT with an odd number of items");
        Ref d = Make(Kind::kDict);
        for (size_t k = 0; k < items.size(); k += 2) RETURN_IF_ERROR(SetItem(d.get(), items[k], items[k + 1]));
        return Push(std::move(d));
      }
      case op::kSetItem:
        RETURN_IF_ERROR(Pop(&c));
        RETURN_IF_ERROR(Pop(&b));
        RETURN_IF_ERROR(Top(&a));
        return SetItem(a.get(), std::move(b), std::move(c));
      case op::kSetItems:
        RETURN_IF_ERROR(PopToMark(&items));
        if (items.size() % 2) return DataLossError("SETITEMS with an odd number of items");
        RETURN_IF_ERROR(Top(&a));
        for (size_t k = 0; k < items.size(); k += 2) RETURN_IF_ERROR(SetItem(a.get(), items[k], items[k + 1]));
        return Status::Ok();
      case op::kAppend:
        RETURN_IF_ERROR(Pop(&b));
        items.push_back(std::move(b));
        [[fallthrough]];
      case op::kAppends:
        if (code == op::kAppends) RETURN_IF_ERROR(PopToMark(&items));
        RETURN_IF_ERROR(Top(&a));
        if (a->kind != Kind::kList) return DataLossError(std::string("APPEND to a ") + KindName(a->kind));
        for (Ref& r : items) {
          RETURN_IF_ERROR(Adopt(a.get(), r));
          a->items.push_back(std::move(r));
        }
        return Status::Ok();
      case op::kReduce: {
        RETURN_IF_ERROR(Pop(&b));
        RETURN_IF_ERROR(Pop(&a));
        if (a->kind != Kind::kGlobal) return DataLossError(std::string("REDUCE on a ") + KindName(a->kind));
        ASSIGN_OR_RETURN(Ref r, Call(a->s, b));
        return Push(std::move(r));
      }
      case op::kBuild:  // state of an OrderedDict (its _metadata) or a tensor: ignored
        RETURN_IF_ERROR(Pop(&b));
        RETURN_IF_ERROR(Top(&a));
        if (a->kind != Kind::kDict && a->kind != Kind::kTensor)
          return UnimplementedError(std::string("BUILD on a ") + KindName(a->kind));
        return Status::Ok();
      case op::kBinPersId: {
        RETURN_IF_ERROR(Pop(&a));
        ASSIGN_OR_RETURN(Ref r, PersistentLoad(a));
        return Push(std::move(r));
      }
      default: {
        char hex[8];
        std::snprintf(hex, sizeof(hex), "0x%02x", code);
        return UnimplementedError(std::string("unsupported pickle opcode ") + hex);
      }
    }
  }

  const std::string& data_;
  caffe2::serialize::PyTorchStreamReader* zip_;
  size_t pos_ = 0;
  std::vector<Ref> stack_;
  std::vector<size_t> marks_;
  std::unordered_map<uint64_t, Ref> memo_;
  std::unordered_map<std::string, Ref> storages_;
};

// The largest uncompressed size any entry of the zip's central directory declares (zip64
// sizes included), so that no record is allocated at a size the file cannot hold: LibTorch's
// getRecord allocates the declared size before reading (a 10-minute libFuzzer run found a
// 1.6 KB file declaring 4 GiB; fuzz/known/). torch.save stores its records uncompressed, so a
// real record is never larger than the file. DATA_LOSS when the directory cannot be read.
StatusOr<uint64_t> LargestDeclaredRecord(const std::string& b) {
  auto u16 = [&](size_t at) -> uint64_t { return static_cast<uint8_t>(b[at]) | (static_cast<uint8_t>(b[at + 1]) << 8); };
  auto u32 = [&](size_t at) -> uint64_t { return u16(at) | (u16(at + 2) << 16); };
  auto u64 = [&](size_t at) -> uint64_t { return u32(at) | (u32(at + 4) << 32); };
  const Status bad = DataLossError("corrupt torch.save zip: unreadable central directory");
  if (b.size() < 22) return bad;
  // The end-of-central-directory record: the last one within the final 64 KiB + 22 bytes.
  size_t eocd = std::string::npos;
  for (size_t i = b.size() - 22 + 1; i-- > 0 && b.size() - i <= 65557;) {
    if (u32(i) == 0x06054b50) {
      eocd = i;
      break;
    }
  }
  if (eocd == std::string::npos) return bad;
  uint64_t entries = u16(eocd + 10), offset = u32(eocd + 16);
  if (entries == 0xFFFF || offset == 0xFFFFFFFF) {  // zip64: locator just before, then the zip64 record
    if (eocd < 20 || u32(eocd - 20) != 0x07064b50) return bad;
    const uint64_t z = u64(eocd - 20 + 8);
    if (b.size() < 56 || z > b.size() - 56 || u32(z) != 0x06064b50) return bad;
    entries = u64(z + 32);
    offset = u64(z + 48);
  }
  uint64_t largest = 0;
  size_t at = offset;
  for (uint64_t n = 0; n < entries; ++n) {
    if (at > b.size() || b.size() - at < 46 || u32(at) != 0x02014b50) return bad;
    uint64_t size = u32(at + 24);
    const size_t name = u16(at + 28), extra = u16(at + 30), comment = u16(at + 32);
    if (b.size() - at - 46 < name + extra + comment) return bad;
    if (size == 0xFFFFFFFF) {  // the zip64 extra field (id 1) holds it, first of its values
      for (size_t e = at + 46 + name, end = e + extra; e + 4 <= end;) {
        const size_t id = u16(e), len = u16(e + 2);
        if (e + 4 + len > end) return bad;
        if (id == 1 && len >= 8) size = u64(e + 4);
        e += 4 + len;
      }
    }
    largest = std::max(largest, size);
    at += 46 + name + extra + comment;
  }
  return largest;
}

StatusOr<TorchSaveFile> Decode(const std::string& bytes, const std::string& path) {
  if (bytes.size() < 4 || std::memcmp(bytes.data(), "PK\x03\x04", 4) != 0) {
    if (bytes.size() >= 2 && static_cast<uint8_t>(bytes[0]) == op::kProto)
      return InvalidArgumentError(
          "legacy torch.save format; re-save with: python3 -c \"import torch; torch.save(torch.load('" + path +
          "', map_location='cpu'), '" + path + "', _use_new_zipfile_serialization=True)\"");
    return DataLossError("not a torch.save zip file (no zip signature)");
  }
  ASSIGN_OR_RETURN(const uint64_t largest, LargestDeclaredRecord(bytes));
  if (largest > bytes.size()) {
    return DataLossError("corrupt torch.save zip: a record declares " + std::to_string(largest) +
                         " bytes, more than the whole file (" + std::to_string(bytes.size()) + ")");
  }
  try {
    caffe2::serialize::PyTorchStreamReader zip(std::make_shared<BytesAdapter>(bytes));
    if (zip.hasRecord("byteorder")) {
      auto [ptr, size] = zip.getRecord("byteorder");
      std::string order(static_cast<const char*>(ptr.get()), size);
      if (order != "little") return UnimplementedError("byteorder '" + order + "' (only little-endian)");
    }
    if (!zip.hasRecord("data.pkl")) return DataLossError("zip has no data.pkl");
    auto [ptr, size] = zip.getRecord("data.pkl");
    std::string pkl(static_cast<const char*>(ptr.get()), size);
    Unpickler unpickler(pkl, &zip);
    ASSIGN_OR_RETURN(Ref top, unpickler.Run());
    if (top->kind != Kind::kDict)
      return InvalidArgumentError(std::string("top level is a ") + KindName(top->kind) + ", expected a dict");
    TorchSaveFile out;
    for (const auto& [key, value] : top->entries) {
      if (key->kind != Kind::kStr) continue;
      switch (value->kind) {
        case Kind::kTensor: out.tensors.emplace_back(key->s, value->tensor); break;
        case Kind::kInt: case Kind::kBool: out.scalars[key->s] = static_cast<double>(value->i); break;
        case Kind::kFloat: out.scalars[key->s] = value->f; break;
        default: break;
      }
    }
    return out;
  } catch (const c10::Error& e) {
    return DataLossError(std::string("corrupt torch.save zip: ") + e.what_without_backtrace());
  } catch (const std::exception& e) {
    return DataLossError(std::string("corrupt torch.save file: ") + e.what());
  }
}

}  // namespace

StatusOr<TorchSaveFile> DecodeTorchSave(const std::string& bytes) { return Decode(bytes, "F"); }

StatusOr<TorchSaveFile> ReadTorchSave(const std::string& path) {
  ASSIGN_OR_RETURN(std::string bytes, ReadFile(path));
  auto out = Decode(bytes, path);
  if (!out.ok()) return out.status().WithContext(path);
  return out;
}

}  // namespace scat
