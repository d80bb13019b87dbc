#include "metrolux/util/log.h"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace metrolux::log {
namespace {
std::atomic<Level> g_level{Level::normal};
std::atomic<int> g_warnings{0};
std::mutex g_mutex;
Sink g_sink = nullptr;
void* g_sink_context = nullptr;
void emit(Level kind, const char* prefix, const std::string& message) {
  std::lock_guard lock(g_mutex);
  if (g_sink)
    g_sink(kind, message, g_sink_context);
  else
    std::fprintf(stderr, "%s%s\n", prefix, message.c_str());
}
}  // namespace

void set_level(Level l) { g_level = l; }
Level level() { return g_level; }
void write_info(const std::string& m) {
  if (g_level >= Level::normal) emit(Level::normal, "", m);
}
void write_verbose(const std::string& m) {
  if (g_level >= Level::verbose) emit(Level::verbose, "", m);
}
void write_warning(const std::string& m) {
  ++g_warnings;
  emit(Level::quiet, "warning: ", m);
}
void set_sink(Sink sink, void* context) {
  std::lock_guard lock(g_mutex);
  g_sink = sink;
  g_sink_context = context;
}
int warning_count() { return g_warnings; }
void reset_warning_count() { g_warnings = 0; }

}  // namespace metrolux::log
