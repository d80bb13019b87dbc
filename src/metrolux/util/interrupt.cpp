#include "metrolux/util/interrupt.h"

#include "metrolux/util/cluster.h"

#include <csignal>
#include <cstring>
#include <unistd.h>

namespace metrolux {
namespace {
std::atomic<bool> g_interrupted{false};
std::atomic<int> g_signal{0};
std::atomic<int> g_loading{0};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free slots");
struct sigaction g_previous_int, g_previous_term, g_previous_usr1;
bool g_usr1 = false;  // SIGUSR1 handled too (a rank of a job)
bool g_installed = false;

// Temp-file slots: state 0 free, 1 being filled, 2 holds a path the handler may unlink.
constexpr int kSlots = 8;
constexpr size_t kPathMax = 4096;
char g_paths[kSlots][kPathMax];
std::atomic<int> g_slot_state[kSlots];

// Removes the temporary files (unlink is async-signal-safe), then the signal's default action.
void end_by_signal(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_slot_state[i].load() == 2) unlink(g_paths[i]);
  struct sigaction dfl;
  std::memset(&dfl, 0, sizeof dfl);
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(sig, &dfl, nullptr);
  raise(sig);
}

extern "C" void on_signal(int sig) {
  const bool first = !g_interrupted.exchange(true);
  if (first && g_loading.load() > 0) {
    // Loading: nothing is done that could be written, so the first signal ends the process.
    static const char message[] = "\nmetrolux: interrupted while loading: stopping\n";
    ssize_t ignored = write(STDERR_FILENO, message, sizeof message - 1);
    (void)ignored;
  } else if (first) {
    g_signal.store(sig);
    static const char message[] =
        "\nmetrolux: interrupted: stopping and writing what is done "
        "(Ctrl-C again to abort without writing)\n";
    ssize_t ignored = write(STDERR_FILENO, message, sizeof message - 1);
    (void)ignored;
    return;
  }
  end_by_signal(sig);  // the second signal (or the first while loading)
}
}  // namespace

void install_interrupt_handler() {
  if (g_installed) return;
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  if (sigaction(SIGINT, &action, &g_previous_int) != 0) return;
  if (sigaction(SIGTERM, &action, &g_previous_term) != 0) {
    sigaction(SIGINT, &g_previous_int, nullptr);
    return;
  }
  // A rank of a job (util/cluster.h): mpirun answers SIGINT/SIGTERM by killing the ranks, but
  // forwards SIGUSR1 to every rank, so SIGUSR1 is the job's "stop and write what is done".
  g_usr1 = cluster::distributed() && sigaction(SIGUSR1, &action, &g_previous_usr1) == 0;
  g_installed = true;
}

void uninstall_interrupt_handler() {
  if (!g_installed) return;
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
  if (g_usr1) sigaction(SIGUSR1, &g_previous_usr1, nullptr);
  g_usr1 = false;
  g_installed = false;
}

std::atomic<bool>& interrupt_flag() { return g_interrupted; }
int interrupt_signal() { return g_signal.load(); }
void reset_interrupt_flag() {
  g_interrupted = false;
  g_signal = 0;
}

LoadingPhase::LoadingPhase() {
  g_loading.fetch_add(1);
  // A signal that came between two loading steps (it only set the flag): nothing is done yet,
  // so it ends the process now, as it would have inside one.
  if (const int sig = g_signal.load(); g_installed && sig != 0) {
    static const char message[] = "\nmetrolux: interrupted while loading: stopping\n";
    ssize_t ignored = write(STDERR_FILENO, message, sizeof message - 1);
    (void)ignored;
    end_by_signal(sig);
  }
}
LoadingPhase::~LoadingPhase() { g_loading.fetch_sub(1); }

int register_temp_file(const char* path) {
  const size_t n = std::strlen(path);
  if (n >= kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slot_state[i].compare_exchange_strong(expected, 1)) {
      std::memcpy(g_paths[i], path, n + 1);
      g_slot_state[i].store(2);
      return i;
    }
  }
  return -1;
}

void unregister_temp_file(int slot) {
  if (slot < 0 || slot >= kSlots) return;
  g_slot_state[slot].store(0);
}

}  // namespace metrolux
