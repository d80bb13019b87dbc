#pragma once
// Ctrl-C handling for long runs. install_interrupt_handler() makes the first SIGINT set a global
// flag (which the render command hands to the solver and the film as their cancel flag, so the
// work done so far is still written); a second SIGINT restores the default action and re-raises
// it, killing the process.
#include <atomic>

namespace metrolux {

// Installs the SIGINT handler (idempotent). Not thread-safe against itself: call from main.
void install_interrupt_handler();
// Restores the SIGINT action that was in place before install_interrupt_handler().
void uninstall_interrupt_handler();
// The flag the first SIGINT sets (never cleared by the handler).
std::atomic<bool>& interrupt_flag();
inline bool interrupt_requested() { return interrupt_flag().load(std::memory_order_relaxed); }
// Clears the flag (tests; a command starting fresh).
void reset_interrupt_flag();

}  // namespace metrolux
