#include "stem/semantics/safetensors.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "stem/core/error.h"

namespace stem::semantics {

namespace {

constexpr std::uint64_t kMaxHeaderBytes = 100u * 1024u * 1024u;

std::size_t elementSize(SafetensorsDtype dtype) {
  switch (dtype) {
    case SafetensorsDtype::kF32:
      return 4;
    case SafetensorsDtype::kF16:
    case SafetensorsDtype::kBF16:
      return 2;
    case SafetensorsDtype::kOther:
      break;
  }
  return 0;
}

SafetensorsDtype dtypeOf(const std::string& name) {
  if (name == "F32") return SafetensorsDtype::kF32;
  if (name == "F16") return SafetensorsDtype::kF16;
  if (name == "BF16") return SafetensorsDtype::kBF16;
  return SafetensorsDtype::kOther;
}

// Byte size of the known multi-byte dtypes, so offsets of unsupported tensors are still checked.
std::size_t anyElementSize(const std::string& name) {
  static const std::map<std::string, std::size_t> sizes = {
      {"F64", 8}, {"F32", 4}, {"F16", 2},  {"BF16", 2},    {"I64", 8},
      {"I32", 4}, {"I16", 2}, {"I8", 1},   {"U64", 8},     {"U32", 4},
      {"U16", 2}, {"U8", 1},  {"BOOL", 1}, {"F8_E4M3", 1}, {"F8_E5M2", 1}};
  const auto it = sizes.find(name);
  return it == sizes.end() ? 0 : it->second;
}

std::uint16_t readU16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

}  // namespace

float halfToFloat(std::uint16_t bits) {
  const std::uint32_t sign = (bits >> 15) & 1u;
  const std::uint32_t exponent = (bits >> 10) & 0x1fu;
  const std::uint32_t mantissa = bits & 0x3ffu;
  float magnitude;
  if (exponent == 0) {
    magnitude = std::ldexp(static_cast<float>(mantissa), -24);  // zero and subnormals
  } else if (exponent == 31) {
    magnitude = mantissa == 0 ? std::numeric_limits<float>::infinity()
                              : std::numeric_limits<float>::quiet_NaN();
  } else {
    magnitude = std::ldexp(static_cast<float>(mantissa | 0x400u), static_cast<int>(exponent) - 25);
  }
  return sign ? -magnitude : magnitude;
}

float bfloat16ToFloat(std::uint16_t bits) {
  return std::bit_cast<float>(static_cast<std::uint32_t>(bits) << 16);
}

std::string shapeToString(const std::vector<std::int64_t>& shape) {
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(shape[i]);
  }
  return out + "]";
}

SafetensorsFile SafetensorsFile::load(const std::string& path) {
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  if (!file) fail(path, ": cannot open safetensors file");
  const std::streamoff size = file.tellg();
  if (size < 0) fail(path, ": cannot read safetensors file");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  file.seekg(0);
  if (size > 0 && !file.read(reinterpret_cast<char*>(bytes.data()), size)) {
    fail(path, ": cannot read safetensors file");
  }
  return parse(std::move(bytes), path);
}

SafetensorsFile SafetensorsFile::parse(std::vector<std::uint8_t> bytes, const std::string& source) {
  SafetensorsFile out;
  out.source_ = source;
  if (bytes.size() < 8) {
    fail(source, ": not a safetensors file (", bytes.size(),
         " bytes, shorter than the 8-byte header size)");
  }
  std::uint64_t header_size = 0;
  for (int i = 7; i >= 0; --i)
    header_size = (header_size << 8) | bytes[static_cast<std::size_t>(i)];
  if (header_size > kMaxHeaderBytes || header_size > bytes.size() - 8) {
    fail(source, ": header size ", header_size, " exceeds the file (", bytes.size(),
         " bytes): truncated or not a safetensors file");
  }
  const char* header_begin = reinterpret_cast<const char*>(bytes.data() + 8);
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(header_begin, header_begin + header_size);
  } catch (const nlohmann::json::exception& e) {
    fail(source, ": header is not valid JSON: ", e.what());
  }
  if (!header.is_object()) fail(source, ": header must be a JSON object");
  out.data_start_ = 8 + static_cast<std::size_t>(header_size);
  const std::size_t data_size = bytes.size() - out.data_start_;

  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  for (const auto& [name, value] : header.items()) {
    if (name == "__metadata__") {
      if (!value.is_object()) fail(source, ": __metadata__ must be an object of strings");
      for (const auto& [key, item] : value.items()) {
        if (!item.is_string()) fail(source, ": __metadata__.", key, " must be a string");
        out.metadata_[key] = item.get<std::string>();
      }
      continue;
    }
    const std::string where = source + ": tensor " + name;
    if (!value.is_object()) fail(where, ": header entry must be an object");
    Entry entry;
    if (!value.contains("dtype") || !value["dtype"].is_string())
      fail(where, ": missing string 'dtype'");
    entry.dtype_name = value["dtype"].get<std::string>();
    entry.dtype = dtypeOf(entry.dtype_name);
    if (!value.contains("shape") || !value["shape"].is_array())
      fail(where, ": missing list 'shape'");
    std::uint64_t numel = 1;
    for (const auto& dim : value["shape"]) {
      if (!dim.is_number_integer() || dim.get<std::int64_t>() < 0) {
        fail(where, ": shape entries must be non-negative integers");
      }
      const auto d = dim.get<std::int64_t>();
      entry.shape.push_back(d);
      if (d != 0 &&
          numel > std::numeric_limits<std::uint64_t>::max() / static_cast<std::uint64_t>(d)) {
        fail(where, ": shape ", dim.dump(), " overflows");
      }
      numel *= static_cast<std::uint64_t>(d);
    }
    const auto& offsets = value.contains("data_offsets") ? value["data_offsets"] : nlohmann::json();
    if (!offsets.is_array() || offsets.size() != 2 || !offsets[0].is_number_unsigned() ||
        !offsets[1].is_number_unsigned()) {
      fail(where, ": 'data_offsets' must be [begin, end] with non-negative integers");
    }
    const auto begin = offsets[0].get<std::uint64_t>();
    const auto end = offsets[1].get<std::uint64_t>();
    if (begin > end || end > data_size) {
      fail(where, ": data_offsets [", begin, ", ", end, "] outside the data section of ", data_size,
           " bytes (truncated file?)");
    }
    const std::size_t element = anyElementSize(entry.dtype_name);
    if (element != 0 && numel > std::numeric_limits<std::uint64_t>::max() / element) {
      fail(where, ": shape ", shapeToString(entry.shape), " of ", entry.dtype_name,
           " overflows the byte size");
    }
    if (element != 0 && numel * element != end - begin) {
      fail(where, ": ", end - begin, " data bytes, but shape ", shapeToString(entry.shape), " of ",
           entry.dtype_name, " needs ", numel * element);
    }
    entry.begin = static_cast<std::size_t>(begin);
    entry.end = static_cast<std::size_t>(end);
    if (end > begin) ranges.emplace_back(entry.begin, entry.end);
    out.entries_.emplace(name, std::move(entry));
  }
  std::sort(ranges.begin(), ranges.end());
  for (std::size_t i = 1; i < ranges.size(); ++i) {
    if (ranges[i].first < ranges[i - 1].second) {
      fail(source, ": tensors overlap in the data section (bytes ", ranges[i].first, " .. ",
           ranges[i - 1].second, ")");
    }
  }
  out.bytes_ = std::move(bytes);
  return out;
}

const SafetensorsFile::Entry& SafetensorsFile::entry(const std::string& name) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) fail(source_, ": tensor ", name, " is missing");
  return it->second;
}

FloatTensor SafetensorsFile::tensor(const std::string& name) const {
  const Entry& e = entry(name);
  if (e.dtype == SafetensorsDtype::kOther) {
    fail(source_, ": tensor ", name, ": dtype ", e.dtype_name,
         " is not supported (accepted: F32, F16, BF16)");
  }
  FloatTensor out;
  out.shape = e.shape;
  const std::size_t size = elementSize(e.dtype);
  const std::size_t n = (e.end - e.begin) / size;
  out.values.resize(n);
  const std::uint8_t* p = bytes_.data() + data_start_ + e.begin;
  switch (e.dtype) {
    case SafetensorsDtype::kF32:
      for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t bits = static_cast<std::uint32_t>(p[4 * i]) |
                             (static_cast<std::uint32_t>(p[4 * i + 1]) << 8) |
                             (static_cast<std::uint32_t>(p[4 * i + 2]) << 16) |
                             (static_cast<std::uint32_t>(p[4 * i + 3]) << 24);
        out.values[i] = std::bit_cast<float>(bits);
      }
      break;
    case SafetensorsDtype::kF16:
      for (std::size_t i = 0; i < n; ++i) out.values[i] = halfToFloat(readU16(p + 2 * i));
      break;
    case SafetensorsDtype::kBF16:
      for (std::size_t i = 0; i < n; ++i) out.values[i] = bfloat16ToFloat(readU16(p + 2 * i));
      break;
    case SafetensorsDtype::kOther:
      break;
  }
  return out;
}

FloatTensor SafetensorsFile::tensor(const std::string& name,
                                    const std::vector<std::int64_t>& expected_shape) const {
  const Entry& e = entry(name);
  if (e.shape != expected_shape) {
    fail(source_, ": tensor ", name, ": shape ", shapeToString(e.shape), ", expected ",
         shapeToString(expected_shape));
  }
  return tensor(name);
}

}  // namespace stem::semantics
