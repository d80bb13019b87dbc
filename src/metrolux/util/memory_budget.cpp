#include "metrolux/util/memory_budget.h"

#include "metrolux/util/error.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <limits>

namespace metrolux {
namespace {

constexpr uint64_t kUnknown = std::numeric_limits<uint64_t>::max();

// "123", "64M", "2G" -> bytes; kUnknown if malformed.
uint64_t parse_size(const std::string& text) {
  if (text.empty()) return kUnknown;
  size_t used = 0;
  unsigned long long value = 0;
  try {
    value = std::stoull(text, &used);
  } catch (const std::exception&) {
    return kUnknown;
  }
  uint64_t scale = 1;
  if (used < text.size()) {
    switch (std::toupper(static_cast<unsigned char>(text[used]))) {
      case 'K':
        scale = 1ull << 10;
        break;
      case 'M':
        scale = 1ull << 20;
        break;
      case 'G':
        scale = 1ull << 30;
        break;
      case 'T':
        scale = 1ull << 40;
        break;
      default:
        return kUnknown;
    }
    if (used + 1 != text.size()) return kUnknown;
  }
  if (value > kUnknown / scale) return kUnknown;
  return value * scale;
}

uint64_t mem_available() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  uint64_t kb = 0;
  std::string unit;
  while (in >> key >> kb) {
    std::getline(in, unit);
    if (key == "MemAvailable:") return kb * 1024;
  }
  return kUnknown;
}

uint64_t read_number(const char* path) {
  std::ifstream in(path);
  std::string text;
  if (!(in >> text) || text == "max") return kUnknown;
  return parse_size(text);
}

// Headroom under the process's cgroup limit, kUnknown if there is no limit.
uint64_t cgroup_headroom() {
  uint64_t limit = read_number("/sys/fs/cgroup/memory.max");
  uint64_t used = read_number("/sys/fs/cgroup/memory.current");
  if (limit == kUnknown) {
    limit = read_number("/sys/fs/cgroup/memory/memory.limit_in_bytes");
    used = read_number("/sys/fs/cgroup/memory/memory.usage_in_bytes");
  }
  if (limit == kUnknown || limit >= (1ull << 60)) return kUnknown;
  if (used == kUnknown) return limit;
  return limit > used ? limit - used : 0;
}

}  // namespace

uint64_t memory_budget_bytes() {
  if (const char* env = std::getenv("METROLUX_MEMORY_BUDGET")) {
    const uint64_t v = parse_size(env);
    if (v != kUnknown) return v;
  }
  return std::min(mem_available(), cgroup_headroom());
}

std::string format_bytes(uint64_t bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024 && u < 6) {
    v /= 1024;
    ++u;
  }
  return u == 0 ? fmt::format("{} bytes", bytes) : fmt::format("{:.3g} {}", v, units[u]);
}

void require_memory(uint64_t bytes, const std::string& what) {
  const uint64_t budget = memory_budget_bytes();
  if (bytes > budget)
    fail(
        "{} needs about {} of memory but only {} is available: refused (it cannot fit; the limit is "
        "the system's available memory, or METROLUX_MEMORY_BUDGET)",
        what, format_bytes(bytes), format_bytes(budget));
}

}  // namespace metrolux
