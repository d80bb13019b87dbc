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

// Where the messages go instead of stderr (the Python module collects them): the sink receives
// each message the level lets through (warnings always) with its level (Level::quiet for a
// warning, normal for info, verbose for verbose). nullptr: stderr again. The sink is called
// under the log's mutex, from any thread.
using Sink = void (*)(Level kind, const std::string& message, void* context);
void set_sink(Sink sink, void* context);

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
