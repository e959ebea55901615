#include "stem/core/error.h"

#include <cstdio>
#include <cstdlib>

namespace stem::detail {

void assertionFailed(const char* expression, const char* file, int line, std::string_view message) {
  std::fprintf(stderr, "stem: assertion `%s` failed at %s:%d: %.*s\n", expression, file, line,
               static_cast<int>(message.size()), message.data());
  std::abort();
}

}  // namespace stem::detail
