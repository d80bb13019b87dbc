#pragma once
// Wall-clock helpers shared by every layer that reports seconds.
#include <chrono>
#include <ctime>

namespace metrolux {

using SteadyClock = std::chrono::steady_clock;

// Seconds elapsed since `start` on the steady clock.
inline double seconds_since(SteadyClock::time_point start) {
  return std::chrono::duration<double>(SteadyClock::now() - start).count();
}

// CPU seconds this process has used so far, all threads (CLOCK_PROCESS_CPUTIME_ID): the
// measure of work on a machine shared with other processes.
inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace metrolux
