#include "core/checkpoint/checkpoint.h"

#include <cstring>

#include "core/io/file.h"
#include "core/util/json_integer.h"
#include "core/util/shape_bytes.h"
#include "core/util/sha256.h"

namespace scat {

using nlohmann::json;

namespace {
constexpr char kMagic[8] = {'S', 'C', 'A', 'T', 'C', 'K', 'P', 'T'};
constexpr char kTrailerMagic[8] = {'S', 'C', 'A', 'T', 'S', 'U', 'M', '1'};
constexpr size_t kPrefix = 24;
constexpr size_t kTrailer = 8 + 32;
constexpr size_t kAlign = 64;

size_t AlignUp(size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

template <typename T>
void Put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <typename T>
T Get(const std::string& in, size_t off) {
  T v;
  std::memcpy(&v, in.data() + off, sizeof v);
  return v;
}

StatusOr<torch::ScalarType> ParseDtype(const std::string& s) {
  if (s == "float32") return torch::kFloat32;
  if (s == "float16") return torch::kFloat16;
  if (s == "bfloat16") return torch::kBFloat16;
  if (s == "float64") return torch::kFloat64;
  if (s == "int64") return torch::kInt64;
  if (s == "int32") return torch::kInt32;
  if (s == "uint8") return torch::kUInt8;
  if (s == "bool") return torch::kBool;
  return DataLossError("checkpoint: unknown tensor dtype '" + s + "'");
}

StatusOr<std::string> DtypeName(torch::ScalarType t) {
  switch (t) {
    case torch::kFloat32: return std::string("float32");
    case torch::kFloat16: return std::string("float16");
    case torch::kBFloat16: return std::string("bfloat16");
    case torch::kFloat64: return std::string("float64");
    case torch::kInt64: return std::string("int64");
    case torch::kInt32: return std::string("int32");
    case torch::kUInt8: return std::string("uint8");
    case torch::kBool: return std::string("bool");
    default: return InvalidArgumentError(std::string("checkpoint: unsupported dtype ") + c10::toString(t));
  }
}
}  // namespace

StatusOr<std::string> EncodeCheckpoint(const Checkpoint& ckpt) {
  std::string payload;
  json index = json::array();
  for (const auto& [name, tensor] : ckpt.tensors) {
    if (!tensor.defined()) return InvalidArgumentError("checkpoint: tensor '" + name + "' is undefined");
    torch::Tensor t = tensor.detach().to(torch::kCPU).contiguous();
    ASSIGN_OR_RETURN(std::string dtype, DtypeName(t.scalar_type()));
    payload.resize(AlignUp(payload.size()), '\0');
    size_t nbytes = t.numel() * t.element_size();
    index.push_back({{"name", name}, {"dtype", dtype}, {"shape", t.sizes().vec()},
                     {"offset", payload.size()}, {"nbytes", nbytes}});
    // An empty tensor's data pointer is null: nothing to copy (as in npy.cc).
    if (nbytes > 0) payload.append(static_cast<const char*>(t.data_ptr()), nbytes);
  }
  CheckpointMetadata meta = ckpt.metadata;
  if (meta.created_at.empty()) meta.created_at = UtcTimestamp();
  meta.weights_sha256 = Sha256Hex(payload);
  std::string header = json{{"metadata", meta.ToJson()}, {"tensors", index}}.dump();

  std::string out(kMagic, 8);
  Put<uint32_t>(out, kCheckpointContainerVersion);
  Put<uint32_t>(out, 0);
  Put<uint64_t>(out, header.size());
  out += header;
  out.resize(AlignUp(out.size()), '\0');
  out += payload;
  std::string digest = Sha256Raw(out);
  out.append(kTrailerMagic, 8);
  out += digest;
  return out;
}

StatusOr<Checkpoint> DecodeCheckpoint(const std::string& bytes) {
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0)
    return InvalidArgumentError("not a scatdepth checkpoint (bad magic)");
  if (bytes.size() < kPrefix + kTrailer)
    return DataLossError("checkpoint is truncated (" + std::to_string(bytes.size()) + " bytes)");
  uint32_t version = Get<uint32_t>(bytes, 8);
  if (version != kCheckpointContainerVersion)
    return UnimplementedError("checkpoint container version " + std::to_string(version) +
                              " is not supported (this build reads " +
                              std::to_string(kCheckpointContainerVersion) + ")");
  uint64_t header_len = Get<uint64_t>(bytes, 16);
  if (header_len > bytes.size() - kPrefix - kTrailer)
    return DataLossError("checkpoint is truncated (header runs past the end of the file)");
  const size_t body = bytes.size() - kTrailer;
  if (std::memcmp(bytes.data() + body, kTrailerMagic, 8) != 0)
    return DataLossError("checkpoint is truncated or corrupted (no checksum trailer)");
  if (Sha256Raw(std::string_view(bytes.data(), body)) != bytes.substr(body + 8, 32))
    return DataLossError("checkpoint checksum mismatch: the file is corrupted");

  json header;
  try {
    header = json::parse(bytes.substr(kPrefix, header_len));
  } catch (const json::exception& e) {
    return DataLossError(std::string("checkpoint header is not valid JSON: ") + e.what());
  }
  Checkpoint ckpt;
  if (!header.contains("metadata") || !header.contains("tensors"))
    return DataLossError("checkpoint header lacks metadata or tensor index");
  ASSIGN_OR_RETURN(ckpt.metadata, CheckpointMetadata::FromJson(header["metadata"]));
  const size_t payload_start = AlignUp(kPrefix + header_len);
  if (payload_start > body) return DataLossError("checkpoint is truncated (no payload)");
  const size_t payload_size = body - payload_start;
  if (!ckpt.metadata.weights_sha256.empty() &&
      Sha256Hex(std::string_view(bytes.data() + payload_start, payload_size)) != ckpt.metadata.weights_sha256)
    return DataLossError("checkpoint weights_sha256 does not match its payload");
  try {
    for (const json& e : header["tensors"]) {
      std::string name = e.at("name").get<std::string>();
      ASSIGN_OR_RETURN(torch::ScalarType dtype, ParseDtype(e.at("dtype").get<std::string>()));
      const json& dims = e.at("shape");
      if (!dims.is_array()) return DataLossError("checkpoint: the shape of '" + name + "' is not a list");
      std::vector<int64_t> shape;
      for (const json& d : dims) {
        const std::optional<int64_t> n = JsonInteger(d, INT64_MIN, INT64_MAX);
        if (!n) return DataLossError("checkpoint: a dimension of '" + name + "' is not an integer: " + d.dump());
        if (*n < 0) return DataLossError("checkpoint: negative dimension in '" + name + "'");
        shape.push_back(*n);
      }
      const std::optional<int64_t> at = JsonInteger(e.at("offset"), 0, INT64_MAX);
      const std::optional<int64_t> size = JsonInteger(e.at("nbytes"), 0, INT64_MAX);
      if (!at || !size)
        return DataLossError("checkpoint: offset and nbytes of '" + name + "' must be non-negative integers");
      const size_t offset = static_cast<size_t>(*at), nbytes = static_cast<size_t>(*size);
      const auto shape_bytes = ShapeBytes(shape, torch::elementSize(dtype));
      if (!shape_bytes) return DataLossError("checkpoint: the shape of '" + name + "' overflows");
      if (*shape_bytes != nbytes) return DataLossError("checkpoint: size of '" + name + "' does not match its shape");
      if (offset > payload_size || nbytes > payload_size - offset)
        return DataLossError("checkpoint: tensor '" + name + "' lies outside the payload");
      torch::Tensor t = torch::empty(shape, dtype);
      if (nbytes > 0) std::memcpy(t.data_ptr(), bytes.data() + payload_start + offset, nbytes);
      ckpt.tensors.emplace_back(std::move(name), std::move(t));
    }
  } catch (const json::exception& e) {
    return DataLossError(std::string("checkpoint tensor index: ") + e.what());
  }
  return ckpt;
}

Status WriteCheckpoint(const std::string& path, const Checkpoint& ckpt, Env* env) {
  ASSIGN_OR_RETURN(std::string bytes, EncodeCheckpoint(ckpt));
  return WriteFileAtomic(path, bytes, env);
}

StatusOr<Checkpoint> ReadCheckpoint(const std::string& path, Env* env) {
  ASSIGN_OR_RETURN(std::string bytes, ReadFile(path, env));
  auto c = DecodeCheckpoint(bytes);
  if (!c.ok()) return c.status().WithContext(path);
  return c;
}

StatusOr<CheckpointMetadata> ReadCheckpointMetadata(const std::string& path) {
  ASSIGN_OR_RETURN(Checkpoint c, ReadCheckpoint(path));
  return c.metadata;
}

}  // namespace scat
