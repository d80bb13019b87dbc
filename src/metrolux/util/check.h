#pragma once
// Invariant checks (docs/DESIGN.md §13), in the spirit of pbrt-v4's util/check.h. A failed CHECK is a bug in
// metrolux, not bad input: bad input is reported by throwing metrolux::Error (util/error.h,
// exit code 1), a bad command line exits with 2; a broken invariant prints where it broke and
// how to reproduce it, then ends the process at once with kInvariantExitCode. It does not throw:
// the state it would unwind through is already wrong.
//
//   CHECK(cond)                  always evaluated
//   CHECK_MSG(cond, fmt, args)   the same, with a fmt-formatted explanation (values involved)
//   DCHECK(cond), DCHECK_MSG     evaluated only in builds without NDEBUG (hot loops); in release
//                                builds the condition is not evaluated at all
//
// The message names the check, its source line, the reproduction context below and the command
// line, e.g.
//   metrolux: internal error: CHECK failed at src/metrolux/solver/deposit_fold.cpp:97: is_finite(st.Ld) (...)
//     while solving 'cornell' (method metropolis, seed 1, 4 chains), iteration 12
//     to reproduce: metrolux render cornell --seed 1
#include <fmt/format.h>

#include <string>

namespace metrolux {

// 70 is EX_SOFTWARE of sysexits.h, "internal software error"; distinct from 1 (bad input),
// 2 (bad command line) and 130 (interrupted).
inline constexpr int kInvariantExitCode = 70;

// Prints the failure (with the reproduction context) to stderr and exits with
// kInvariantExitCode, from whichever thread it is called.
[[noreturn]] void check_failed(const char* file, int line, const char* condition, const std::string& message);

// ---- reproduction context ---------------------------------------------------------------------
// The command line of the process (set once by main) and a description of the work in progress,
// set by the driver of that work (the solver: scene, method, seed, chains, and the iteration).
// Both are printed by a failed check. Safe to read from any thread while set.
void set_reproduction_command(int argc, const char* const* argv);

class ReproductionScope {
 public:
  // Describes the work from now until destruction (restores the previous description then).
  explicit ReproductionScope(std::string description);
  ~ReproductionScope();
  ReproductionScope(const ReproductionScope&) = delete;
  ReproductionScope& operator=(const ReproductionScope&) = delete;

  // The iteration now running (printed after the description; < 0: none).
  void set_iteration(int iteration);

 private:
  std::string previous_;
  int previous_iteration_;
};

// The lines a failed check prints after its first one (for tests and error reports).
std::string reproduction_context();

}  // namespace metrolux

#define CHECK(condition)                                                       \
  do {                                                                         \
    if (!(condition)) [[unlikely]]                                             \
      ::metrolux::check_failed(__FILE__, __LINE__, #condition, std::string()); \
  } while (false)

#define CHECK_MSG(condition, ...)                                                         \
  do {                                                                                    \
    if (!(condition)) [[unlikely]]                                                        \
      ::metrolux::check_failed(__FILE__, __LINE__, #condition, fmt::format(__VA_ARGS__)); \
  } while (false)

#ifdef NDEBUG
#define DCHECK(condition) \
  do {                    \
  } while (false && (condition))
#define DCHECK_MSG(condition, ...) \
  do {                             \
  } while (false && (condition))
#else
#define DCHECK(condition) CHECK(condition)
#define DCHECK_MSG(condition, ...) CHECK_MSG(condition, __VA_ARGS__)
#endif
