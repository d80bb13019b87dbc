#pragma once
// Process-wide count of the rays the Embree caster has cast (closest-hit and occlusion), kept per
// thread so that counting costs no contention: each thread increments its own slot, and
// total_rays_cast() sums all slots. Measure a piece of work as the difference of two totals
// (other casting going on at the same time is counted too).
#include <atomic>
#include <cstdint>

namespace metrolux {

namespace detail {
std::atomic<uint64_t>& this_thread_ray_slot();  // registers the thread's slot on first use
}

inline void count_ray() {
  thread_local std::atomic<uint64_t>& slot = detail::this_thread_ray_slot();
  // Only this thread writes its slot: a relaxed load + store, no locked instruction.
  slot.store(slot.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}

// Rays cast so far by all threads of the process.
uint64_t total_rays_cast();

}  // namespace metrolux
