#pragma once
// Ctrl-C / SIGTERM handling for long runs. install_interrupt_handler() makes the first SIGINT or
// SIGTERM set a global flag (which the render command hands to the solver, the image pass and
// the path tracer as their cancel flag: each stops within a fraction of a second and the work
// done so far is still written); a second SIGINT or SIGTERM removes the temporary files of
// writes in progress (util/atomic_file.h), so that no output is touched, restores the default
// action and re-raises the signal, ending the process at once. In a job of several processes
// (util/cluster.h) SIGUSR1 acts as SIGINT does too: mpirun forwards it to every rank (SIGINT and
// SIGTERM to mpirun kill the ranks), docs/DESIGN.md §13.
#include <atomic>

namespace metrolux {

// Installs the SIGINT and SIGTERM handlers (idempotent). Not thread-safe against itself: call
// from main.
void install_interrupt_handler();
// Restores the SIGINT and SIGTERM actions that were in place before install_interrupt_handler().
void uninstall_interrupt_handler();
// The flag the first SIGINT/SIGTERM sets (never cleared by the handler).
std::atomic<bool>& interrupt_flag();
inline bool interrupt_requested() { return interrupt_flag().load(std::memory_order_relaxed); }
// The signal that set the flag (SIGINT or SIGTERM), 0 if none or if set by other means.
int interrupt_signal();
// Clears the flag (tests; a command starting fresh).
void reset_interrupt_flag();

// While a LoadingPhase is alive (the command is reading its inputs: nothing is done yet that
// could be written), the first SIGINT/SIGTERM already ends the process as a second one does
// (temporary files removed, default action re-raised), instead of setting the flag that only
// the solver and the image passes look at. A LoadingPhase that starts after a signal has set the
// flag (it came between two loading steps) ends the process the same way. Nestable; thread-safe.
class LoadingPhase {
 public:
  LoadingPhase();
  ~LoadingPhase();
  LoadingPhase(const LoadingPhase&) = delete;
  LoadingPhase& operator=(const LoadingPhase&) = delete;
};

// Temporary files the second signal removes before ending the process. register_temp_file()
// copies `path` (up to 4095 bytes) into one of a few fixed slots and returns its slot, or -1 if
// none is free or the path is too long (the file is then simply not cleaned up on abort);
// unregister_temp_file(slot) frees it (a no-op for -1). Both are thread-safe.
int register_temp_file(const char* path);
void unregister_temp_file(int slot);

}  // namespace metrolux
