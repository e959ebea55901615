#pragma once
// Reader of the safetensors format (the `model.safetensors` files of BERT checkpoints):
//   8 bytes little-endian u64 N | N bytes UTF-8 JSON header | raw tensor data.
// The header maps tensor names to {"dtype", "shape", "data_offsets": [begin, end]} (offsets
// relative to the start of the data section) plus an optional "__metadata__" map of strings.
// Supported dtypes: F32, F16, BF16 (converted to float on load); anything else is an error when
// the tensor is requested. Every inconsistency (truncated file, header not JSON, offsets outside
// the data, size != prod(shape) * element size, overlapping tensors) throws stem::Error naming
// the file and the tensor.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace stem::semantics {

enum class SafetensorsDtype { kF32, kF16, kBF16, kOther };

/// A tensor converted to float, row-major (last index fastest).
struct FloatTensor {
  std::vector<std::int64_t> shape;
  std::vector<float> values;
  std::size_t numel() const { return values.size(); }
};

/// Half-precision conversions (IEEE binary16 and bfloat16 bit patterns -> float).
float halfToFloat(std::uint16_t bits);
float bfloat16ToFloat(std::uint16_t bits);

class SafetensorsFile {
 public:
  struct Entry {
    std::string dtype_name;  // as written in the header, e.g. "F16"
    SafetensorsDtype dtype = SafetensorsDtype::kOther;
    std::vector<std::int64_t> shape;
    std::size_t begin = 0;  // byte offsets into the data section
    std::size_t end = 0;
  };

  /// Reads and validates the whole file (header and data bytes are kept in memory).
  static SafetensorsFile load(const std::string& path);
  /// Parses an in-memory file image; `source` names it in messages.
  static SafetensorsFile parse(std::vector<std::uint8_t> bytes, const std::string& source);

  const std::string& source() const { return source_; }
  bool has(const std::string& name) const { return entries_.count(name) != 0; }
  const std::map<std::string, Entry>& entries() const { return entries_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  /// Header entry; throws naming the file when the tensor is absent.
  const Entry& entry(const std::string& name) const;
  /// The tensor converted to float; throws for absent tensors or unsupported dtypes.
  FloatTensor tensor(const std::string& name) const;
  /// Same, and checks the shape; throws "<file>: tensor <name>: shape [a, b], expected [c, d]".
  FloatTensor tensor(const std::string& name,
                     const std::vector<std::int64_t>& expected_shape) const;

 private:
  std::string source_;
  std::vector<std::uint8_t> bytes_;
  std::size_t data_start_ = 0;
  std::map<std::string, Entry> entries_;
  std::map<std::string, std::string> metadata_;
};

/// "[a, b, c]".
std::string shapeToString(const std::vector<std::int64_t>& shape);

}  // namespace stem::semantics
