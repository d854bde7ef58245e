#include "core/io/npy.h"

#include <cstring>
#include <regex>

#include "core/io/file.h"
#include "core/util/shape_bytes.h"

namespace scat {

namespace {
const char kMagic[] = "\x93NUMPY";

StatusOr<std::string> DescrOf(torch::ScalarType t) {
  switch (t) {
    case torch::kFloat32: return std::string("<f4");
    case torch::kFloat64: return std::string("<f8");
    case torch::kUInt8: return std::string("|u1");
    case torch::kInt16: return std::string("<i2");
    case torch::kInt32: return std::string("<i4");
    case torch::kInt64: return std::string("<i8");
    case torch::kBool: return std::string("|b1");
    default: return InvalidArgumentError(std::string("npy: unsupported dtype ") + c10::toString(t));
  }
}
}  // namespace

StatusOr<std::string> EncodeNpy(const torch::Tensor& tensor) {
  if (!tensor.defined()) return InvalidArgumentError("npy: undefined tensor");
  torch::Tensor t = tensor.detach().to(torch::kCPU).contiguous();
  ASSIGN_OR_RETURN(std::string descr, DescrOf(t.scalar_type()));
  std::string shape = "(";
  for (int64_t i = 0; i < t.dim(); ++i) {
    shape += std::to_string(t.size(i));
    if (t.dim() == 1 || i + 1 < t.dim()) shape += ",";
    if (i + 1 < t.dim()) shape += " ";
  }
  shape += ")";
  std::string header = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out(kMagic, 6);
  out += '\x01';
  out += '\x00';
  uint16_t len = static_cast<uint16_t>(header.size());
  out += static_cast<char>(len & 0xff);
  out += static_cast<char>(len >> 8);
  out += header;
  if (t.numel() > 0) out.append(static_cast<const char*>(t.data_ptr()), t.numel() * t.element_size());
  return out;
}

StatusOr<torch::Tensor> DecodeNpy(const std::string& bytes) {
  if (bytes.size() < 10 || std::memcmp(bytes.data(), kMagic, 6) != 0)
    return InvalidArgumentError("npy: not a .npy file (bad magic)");
  int major = static_cast<unsigned char>(bytes[6]);
  size_t header_len, offset;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) return DataLossError("npy: truncated header");
    uint32_t l;
    std::memcpy(&l, bytes.data() + 8, 4);
    header_len = l;
    offset = 12;
  } else {
    return InvalidArgumentError("npy: unsupported format version " + std::to_string(major));
  }
  if (offset + header_len > bytes.size()) return DataLossError("npy: truncated header");
  std::string header = bytes.substr(offset, header_len);
  std::smatch m;
  if (!std::regex_search(header, m, std::regex("'descr':\\s*'([^']+)'")))
    return InvalidArgumentError("npy: header has no descr");
  std::string descr = m[1];
  if (std::regex_search(header, m, std::regex("'fortran_order':\\s*True")))
    return InvalidArgumentError("npy: fortran_order arrays are not supported");
  if (!std::regex_search(header, m, std::regex("'shape':\\s*\\(([^)]*)\\)")))
    return InvalidArgumentError("npy: header has no shape");
  std::vector<int64_t> shape;
  std::string dims = m[1];
  std::regex num("[0-9]+");
  for (auto it = std::sregex_iterator(dims.begin(), dims.end(), num); it != std::sregex_iterator(); ++it) {
    // At most 18 digits: below 2^63, so the conversion cannot overflow (found by reading for
    // the npy fuzz target: std::stoll threw out_of_range on a longer one).
    if (it->str().size() > 18) return DataLossError("npy: dimension " + it->str().substr(0, 24) + "... is too large");
    shape.push_back(std::stoll(it->str()));
  }
  torch::ScalarType type;
  if (descr == "<f4") type = torch::kFloat32;
  else if (descr == "<f8") type = torch::kFloat64;
  else if (descr == "|u1" || descr == "<u1") type = torch::kUInt8;
  else if (descr == "<i2") type = torch::kInt16;
  else if (descr == "<u2") type = torch::kInt32;  // widened below
  else if (descr == "<i4") type = torch::kInt32;
  else if (descr == "<i8") type = torch::kInt64;
  else if (descr == "|b1") type = torch::kBool;
  else return InvalidArgumentError("npy: unsupported dtype " + descr);
  size_t data_off = offset + header_len;
  size_t elem = descr == "<u2" ? 2 : torch::elementSize(type);
  const auto shape_bytes = ShapeBytes(shape, elem);
  if (!shape_bytes) return DataLossError("npy: the shape overflows");
  const uint64_t need = *shape_bytes;
  const int64_t numel = static_cast<int64_t>(need / elem);
  if (bytes.size() - data_off < need)
    return DataLossError("npy: truncated data (" + std::to_string(bytes.size() - data_off) + " bytes, need " +
                         std::to_string(need) + ")");
  if (descr == "<u2") {
    auto u16 = torch::empty({numel}, torch::kInt32);
    const auto* src = reinterpret_cast<const unsigned char*>(bytes.data() + data_off);
    auto* dst = u16.data_ptr<int32_t>();
    for (int64_t i = 0; i < numel; ++i) dst[i] = src[2 * i] | (src[2 * i + 1] << 8);
    return u16.view(shape);
  }
  auto t = torch::empty(shape, type);
  // An empty tensor's data pointer is null, which memcpy may not be given even for 0 bytes
  // (found by the npy fuzz target under UBSan).
  if (need > 0) std::memcpy(t.data_ptr(), bytes.data() + data_off, need);
  return t;
}

Status WriteNpy(const std::string& path, const torch::Tensor& t) {
  ASSIGN_OR_RETURN(std::string bytes, EncodeNpy(t));
  return WriteFileAtomic(path, bytes);
}

StatusOr<torch::Tensor> ReadNpy(const std::string& path) {
  ASSIGN_OR_RETURN(std::string bytes, ReadFile(path));
  auto t = DecodeNpy(bytes);
  if (!t.ok()) return t.status().WithContext(path);
  return t;
}

}  // namespace scat
