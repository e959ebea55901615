#include "stem/core/paths.h"

#include <cstdlib>
#include <filesystem>

#include "stem/core/error.h"

#ifndef STEM_SOURCE_DIR
#error "STEM_SOURCE_DIR must be defined (src/stem/core/CMakeLists.txt)"
#endif
#ifndef STEM_BINARY_DIR
#error "STEM_BINARY_DIR must be defined (src/stem/core/CMakeLists.txt)"
#endif
#ifndef STEM_INSTALL_DATADIR
#error "STEM_INSTALL_DATADIR must be defined (src/stem/core/CMakeLists.txt)"
#endif

namespace stem {

namespace fs = std::filesystem;

std::string executablePath() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.string();
}

namespace {

bool holdsConfig(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "config", ec);
}

/// True when `path` lies inside `dir` (both absolute, compared component-wise).
bool isInside(const fs::path& path, const fs::path& dir) {
  const fs::path rel = path.lexically_normal().lexically_relative(dir.lexically_normal());
  return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

std::string dataDirectory() {
  if (const char* env = std::getenv("STEM_DATA_DIR"); env != nullptr && *env != '\0') return env;
  const std::string exe = executablePath();
  if (!exe.empty()) {
    const fs::path installed = (fs::path(exe).parent_path() / ".." / "share" / "stem");
    if (holdsConfig(installed)) return installed.lexically_normal().string();
    if (isInside(exe, STEM_BINARY_DIR)) return STEM_SOURCE_DIR;
  }
  if (holdsConfig(STEM_INSTALL_DATADIR)) return STEM_INSTALL_DATADIR;
  fail("stem's data directory (config/, scenes/) was not found: not next to the executable '", exe,
       "' (../share/stem), not in the install prefix '", STEM_INSTALL_DATADIR,
       "', and the executable is not in the build tree '", STEM_BINARY_DIR,
       "'; set STEM_DATA_DIR to the directory holding config/ and scenes/");
}

}  // namespace stem
