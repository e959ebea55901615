#pragma once
// Helpers shared by the semantics tests.

#include <cstdint>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "stem/core/error.h"

namespace stem::test {

/// The message of the stem::Error thrown by `action`, or "<no error>".
inline std::string errorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const Error& e) {
    return e.what();
  }
  return "<no error>";
}

inline std::string semanticsData(const std::string& name) {
  return std::string(STEM_TEST_DATA_DIR) + "/semantics/" + name;
}

inline std::vector<std::uint8_t> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

inline void writeBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

inline void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

}  // namespace stem::test
