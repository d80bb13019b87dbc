#pragma once
// How the `metrolux` module runs a long library call: on a worker thread with the GIL released,
// while the calling thread waits, forwards progress to the caller's Python callback and checks
// for signals. Ctrl-C (or an exception in the callback) sets the call's cancel flag; every
// phase then stops soon (cli/render_run.h) and the call raises KeyboardInterrupt (or the
// callback's exception) with its partial result discarded. Calls run one at a time (the log's
// level and sink are process-wide). The log is captured: info lines go to stderr only with
// verbose, warnings become Python warnings (metrolux.Warning) when the call returns.
#include "metrolux/cli/render_run.h"

#include <pybind11/pybind11.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

namespace metrolux::python {

namespace py = pybind11;

// Progress reported by the phases (from any thread) and read by the waiting thread.
class ProgressRelay {
 public:
  void post(const cli::RunProgress& p);
  // The last report if there is one not yet taken.
  std::optional<cli::RunProgress> take();

 private:
  std::mutex mutex_;
  cli::RunProgress last_;
  bool fresh_ = false;
};

// One call's context: its cancel flag, progress relay and options.
struct CallContext {
  std::atomic<bool> cancel{false};
  ProgressRelay relay;
  py::object callback;  // None or callable(fraction, rays_per_second, noise, phase)
  bool verbose = false;
  // What the phases take: the observer posts to the relay (nothing without a callback).
  cli::ProgressObserver observer();
  ProgressOptions progress_options() const;  // bars on stderr only with verbose
};

// Runs `work` as described above and returns when it has finished. Rethrows its exception
// (metrolux::Error and the CLI's UsageError are translated by the module), or raises
// KeyboardInterrupt / the callback's exception if the call was cancelled.
void run_call(CallContext& context, const std::function<void()>& work);

// The Python warning category of the library's warnings (set by the module at import).
void set_warning_category(PyObject* category);

}  // namespace metrolux::python
