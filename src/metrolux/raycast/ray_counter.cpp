#include "metrolux/raycast/ray_counter.h"

#include <deque>
#include <mutex>

namespace metrolux {
namespace {
std::mutex g_mutex;
std::deque<std::atomic<uint64_t>> g_slots;  // never shrinks: slots outlive their threads
}  // namespace

namespace detail {
std::atomic<uint64_t>& this_thread_ray_slot() {
  std::lock_guard lock(g_mutex);
  return g_slots.emplace_back(0);
}
}  // namespace detail

uint64_t total_rays_cast() {
  std::lock_guard lock(g_mutex);
  uint64_t sum = 0;
  for (const auto& s : g_slots) sum += s.load(std::memory_order_relaxed);
  return sum;
}

}  // namespace metrolux
