#pragma once
// Logging to stderr: info (silenced by --quiet), warnings (always), with a global verbosity.
// Warnings are also counted so tests can check that a loader warned.
#include <fmt/format.h>

#include <string>

namespace metrolux::log {

enum class Level { quiet = 0, normal = 1, verbose = 2 };

void set_level(Level level);
Level level();

void write_info(const std::string& message);
void write_warning(const std::string& message);
void write_verbose(const std::string& message);

// Number of warnings emitted since program start (or since reset_warning_count()).
int warning_count();
void reset_warning_count();

template <typename... Args>
void info(fmt::format_string<Args...> format, Args&&... args) {
  write_info(fmt::format(format, std::forward<Args>(args)...));
}
template <typename... Args>
void warn(fmt::format_string<Args...> format, Args&&... args) {
  write_warning(fmt::format(format, std::forward<Args>(args)...));
}
template <typename... Args>
void verbose(fmt::format_string<Args...> format, Args&&... args) {
  write_verbose(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace metrolux::log
