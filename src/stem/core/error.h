#pragma once
// stem's error policy (STYLE.md rule 11):
//  * broken invariants (programming errors) are STEM_ASSERT, active in every build but `release`;
//  * bad input (files, configs, images, poses) throws stem::Error at the boundary, with a message that
//    names the file or config, the field, and the accepted range.

#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace stem {

/// The one exception type stem throws on bad user input.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Builds a message from streamable parts and throws stem::Error.
template <typename... Parts>
[[noreturn]] void fail(const Parts&... parts) {
  std::ostringstream message;
  (message << ... << parts);
  throw Error(message.str());
}

/// Throws stem::Error "<owner>.<field> = <value>: <accepted>" unless `ok`.
/// Used by every config's validate(), e.g. checkField(r > 0, "OccupancyConfig", "resolution_m", r, "must be > 0").
template <typename Value>
void checkField(bool ok, std::string_view owner, std::string_view field, const Value& value,
                std::string_view accepted) {
  if (!ok) fail(owner, ".", field, " = ", value, ": ", accepted);
}

namespace detail {
[[noreturn]] void assertionFailed(const char* expression, const char* file, int line,
                                  std::string_view message);
}  // namespace detail

}  // namespace stem

#ifdef NDEBUG
#define STEM_ASSERT(condition, message) ((void)0)
#else
/// Aborts with file, line and message when a programming invariant is broken.
#define STEM_ASSERT(condition, message)                                        \
  ((condition) ? (void)0                                                       \
               : ::stem::detail::assertionFailed(#condition, __FILE__, __LINE__, \
                                                 (message)))
#endif
