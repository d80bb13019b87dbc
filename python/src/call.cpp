// Long calls of the `metrolux` module (call.h).
#include "call.h"

#include "metrolux/raycast/ray_counter.h"
#include "metrolux/util/log.h"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <thread>
#include <vector>

namespace metrolux::python {
namespace {

std::mutex g_call_mutex;              // one call at a time: the log level and sink are process-wide
thread_local bool t_in_call = false;  // this thread is waiting for a call (a progress callback runs)
PyObject* g_warning_category = nullptr;

// The log as one call sees it: warnings collected, info and verbose lines printed only when asked.
struct LogCapture {
  std::vector<std::string> warnings;
  bool verbose = false;
  log::Level saved_level = log::level();

  explicit LogCapture(bool verbose_) : verbose(verbose_) {
    log::set_level(verbose ? log::Level::normal : log::Level::quiet);
    log::set_sink(&LogCapture::sink, this);
  }
  ~LogCapture() {
    log::set_sink(nullptr, nullptr);
    log::set_level(saved_level);
  }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;

  static void sink(log::Level kind, const std::string& message, void* context) {
    auto* self = static_cast<LogCapture*>(context);
    if (kind == log::Level::quiet)
      self->warnings.push_back(message);  // under the log's mutex
    else if (self->verbose)
      std::fprintf(stderr, "%s\n", message.c_str());
  }
};

// How often the waiting thread forwards progress and checks for Ctrl-C: often enough to answer at
// once, seldom enough to cost nothing (each wake takes the GIL: 28 ms of CPU in a 9 s render at
// 20 ms on the loaded 2-core machine, 2.4% of the render's CPU; at 100 ms a fifth of that).
constexpr auto kPollInterval = std::chrono::milliseconds(100);

}  // namespace

void ProgressRelay::post(const cli::RunProgress& p) {
  std::lock_guard lock(mutex_);
  last_ = p;
  fresh_ = true;
}

std::optional<cli::RunProgress> ProgressRelay::take() {
  std::lock_guard lock(mutex_);
  if (!fresh_) return std::nullopt;
  fresh_ = false;
  return last_;
}

cli::ProgressObserver CallContext::observer() {
  if (callback.is_none()) return {};
  return [this](const cli::RunProgress& p) { relay.post(p); };
}

ProgressOptions CallContext::progress_options() const {
  ProgressOptions o;
  o.enabled = verbose;
  o.counter = [] { return total_rays_cast(); };
  return o;
}

void set_warning_category(PyObject* category) { g_warning_category = category; }

void run_call(CallContext& context, const std::function<void()>& work) {
  if (t_in_call) throw std::runtime_error("metrolux: a call from inside a progress callback is not supported");
  std::unique_lock<std::mutex> call_lock(g_call_mutex, std::defer_lock);
  {
    py::gil_scoped_release release;
    call_lock.lock();
  }
  LogCapture capture(context.verbose);
  struct InCall {
    InCall() { t_in_call = true; }
    ~InCall() { t_in_call = false; }
  } in_call;
  std::mutex done_mutex;
  std::condition_variable done_cv;
  bool done = false;
  std::exception_ptr failure;
  std::thread worker([&] {
    try {
      work();
    } catch (...) {
      failure = std::current_exception();
    }
    std::lock_guard lock(done_mutex);
    done = true;
    done_cv.notify_all();
  });
  std::optional<py::error_already_set> stop;  // KeyboardInterrupt or the callback's exception
  auto forward_progress = [&] {
    if (context.callback.is_none() || stop) return;
    if (auto p = context.relay.take()) {
      try {
        context.callback(p->fraction, p->rays_per_second, p->noise, p->phase);
      } catch (py::error_already_set& e) {
        stop.emplace(std::move(e));
        context.cancel = true;
      }
    }
  };
  for (;;) {
    bool finished = false;
    {
      py::gil_scoped_release release;
      std::unique_lock lock(done_mutex);
      finished = done_cv.wait_for(lock, kPollInterval, [&] { return done; });
    }
    if (finished) break;
    forward_progress();
    if (!stop && PyErr_CheckSignals() != 0) {  // the signal's Python handler raised (Ctrl-C)
      stop.emplace();
      context.cancel = true;
    }
  }
  {
    py::gil_scoped_release release;
    worker.join();
  }
  forward_progress();
  for (const std::string& w : capture.warnings)
    if (PyErr_WarnEx(g_warning_category ? g_warning_category : PyExc_UserWarning, w.c_str(), 1) != 0)
      throw py::error_already_set();
  if (stop) throw std::move(*stop);
  if (failure) std::rethrow_exception(failure);
}

}  // namespace metrolux::python
