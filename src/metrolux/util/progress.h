#pragma once
// A one-line progress bar on stderr:
//   "label [=====>    ]  42.0%  0:12 elapsed  ETA 0:16  3.21 Mrays/s  noise 0.052"
// (the rate when a counter is given, then the note of set_note, e.g. a convergence figure).
// Drawn only on rank 0 of a job (util/cluster.h), only if stderr is a terminal (or `force`), never before
// `delay_seconds` have passed (so work under ~1 s stays silent), and redrawn at most every `min_interval_seconds`.
// update() may be called from any thread at any rate; it returns at once when there is nothing to draw.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <mutex>
#include <string>

namespace metrolux {

struct ProgressOptions {
  bool enabled = true;                // false (e.g. --quiet): never draws
  bool force = false;                 // draw even if the stream is not a terminal
  double delay_seconds = 1.0;         // nothing is drawn before this much time has passed
  double min_interval_seconds = 0.1;  // at most ~10 redraws per second
  int bar_width = 30;
  std::FILE* stream = nullptr;  // nullptr: stderr
  // If set: a running count (e.g. total_rays_cast) whose rate since the bar's construction is
  // drawn as "<rate> M<counter_unit>/s".
  std::function<uint64_t()> counter;
  std::string counter_unit = "rays";
};

class ProgressBar {
 public:
  explicit ProgressBar(std::string label, const ProgressOptions& options = {});
  ~ProgressBar();  // finish()
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Records progress (clamped to [0, 1]; decreasing values are ignored) and redraws if due.
  // Thread-safe.
  void update(double fraction);
  // Sets the text drawn after the rate (e.g. "noise 0.052"). Thread-safe.
  void set_note(std::string note);
  // Draws the final state (if anything was drawn before) and ends the line. Idempotent.
  void finish();

  // Number of times the bar was drawn (for tests).
  int draw_count() const { return draws_.load(); }
  // Seconds since construction.
  double elapsed_seconds() const;

  // True if stderr is a terminal.
  static bool stderr_is_terminal();
  // "m:ss" or "h:mm:ss" for a duration in seconds (negative or non-finite: "--:--").
  static std::string format_duration(double seconds);

 private:
  void draw(double fraction, double elapsed);  // mutex_ held

  std::string label_;
  ProgressOptions options_;
  bool active_;  // allowed to draw at all
  std::chrono::steady_clock::time_point start_;
  std::atomic<double> fraction_{0.0};
  std::atomic<double> next_draw_at_;  // elapsed seconds of the next allowed redraw
  std::atomic<int> draws_{0};
  std::atomic<bool> finished_{false};
  uint64_t counter_start_ = 0;
  std::string note_;  // guarded by mutex_
  std::mutex mutex_;
};

}  // namespace metrolux
