#pragma once
// Wall-clock helpers shared by every layer that reports seconds.
#include <chrono>

namespace metrolux {

using SteadyClock = std::chrono::steady_clock;

// Seconds elapsed since `start` on the steady clock.
inline double seconds_since(SteadyClock::time_point start) {
  return std::chrono::duration<double>(SteadyClock::now() - start).count();
}

}  // namespace metrolux
