#include "metrolux/util/interrupt.h"

#include <csignal>
#include <cstring>
#include <unistd.h>

namespace metrolux {
namespace {
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT handler needs a lock-free flag");
struct sigaction g_previous;
bool g_installed = false;

extern "C" void on_sigint(int) {
  if (!g_interrupted.exchange(true)) {
    static const char message[] =
        "\nmetrolux: interrupted: finishing the current chunk and writing what is done "
        "(Ctrl-C again to abort)\n";
    ssize_t ignored = write(STDERR_FILENO, message, sizeof message - 1);
    (void)ignored;
    return;
  }
  // Second Ctrl-C: default action (terminate).
  struct sigaction dfl;
  std::memset(&dfl, 0, sizeof dfl);
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(SIGINT, &dfl, nullptr);
  raise(SIGINT);
}
}  // namespace

void install_interrupt_handler() {
  if (g_installed) return;
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = on_sigint;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  if (sigaction(SIGINT, &action, &g_previous) == 0) g_installed = true;
}

void uninstall_interrupt_handler() {
  if (!g_installed) return;
  sigaction(SIGINT, &g_previous, nullptr);
  g_installed = false;
}

std::atomic<bool>& interrupt_flag() { return g_interrupted; }
void reset_interrupt_flag() { g_interrupted = false; }

}  // namespace metrolux
