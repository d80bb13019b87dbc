#include "metrolux/util/log.h"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace metrolux::log {
namespace {
std::atomic<Level> g_level{Level::normal};
std::atomic<int> g_warnings{0};
std::mutex g_mutex;
void emit(const char* prefix, const std::string& message) {
  std::lock_guard lock(g_mutex);
  std::fprintf(stderr, "%s%s\n", prefix, message.c_str());
}
}  // namespace

void set_level(Level l) { g_level = l; }
Level level() { return g_level; }
void write_info(const std::string& m) {
  if (g_level >= Level::normal) emit("", m);
}
void write_verbose(const std::string& m) {
  if (g_level >= Level::verbose) emit("", m);
}
void write_warning(const std::string& m) {
  ++g_warnings;
  emit("warning: ", m);
}
int warning_count() { return g_warnings; }
void reset_warning_count() { g_warnings = 0; }

}  // namespace metrolux::log
