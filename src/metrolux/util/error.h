#pragma once
// Errors a user can act on: every failure that comes from input (a file, an option) is thrown as
// metrolux::Error with a message that names the file and says what is wrong. The CLI catches it,
// prints it and exits non-zero; nothing below the CLI calls exit().
#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace metrolux {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws Error with a fmt-formatted message.
template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace metrolux
