#pragma once
// Shared helpers of the fuzz targets (docs/robustness.md). The contract of every parser is that an
// input either parses or throws stem::Error; any other exception aborts here, so libFuzzer (or the
// corpus driver of the normal build) reports it together with crashes and sanitizer findings.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "stem/core/error.h"

namespace stem::fuzz {

/// Runs `parse`; stem::Error is the accepted outcome of bad input, anything else aborts.
template <typename Parse>
void expectParsesOrError(Parse&& parse) {
  try {
    parse();
  } catch (const stem::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: exception other than stem::Error: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz: exception other than stem::Error (not a std::exception)\n");
    std::abort();
  }
}

/// A private scratch directory of this process ($TMPDIR or /tmp), removed at exit.
inline const std::string& scratchDirectory() {
  struct Scratch {
    std::string path;
    Scratch() {
      const char* tmp = std::getenv("TMPDIR");
      std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/stem-fuzz-XXXXXX";
      if (::mkdtemp(pattern.data()) == nullptr) {
        std::perror("fuzz: mkdtemp");
        std::abort();
      }
      path = pattern;
    }
    ~Scratch() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Scratch scratch;
  return scratch.path;
}

/// Writes the bytes to <scratch>/<name> (replacing it) and returns the path.
inline std::string writeScratchFile(const std::string& name, const std::uint8_t* data,
                                    std::size_t size) {
  const std::string path = scratchDirectory() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace stem::fuzz
