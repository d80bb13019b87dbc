#include "metrolux/util/progress.h"

#include "metrolux/util/cluster.h"
#include "metrolux/util/timer.h"

#include <algorithm>
#include <cmath>
#include <unistd.h>

#include <fmt/format.h>

namespace metrolux {

ProgressBar::ProgressBar(std::string label, const ProgressOptions& options)
    : label_(std::move(label)),
      options_(options),
      start_(std::chrono::steady_clock::now()),
      next_draw_at_(options.delay_seconds) {
  if (!options_.stream) options_.stream = stderr;
  bool terminal = options_.stream == stderr ? stderr_is_terminal() : isatty(fileno(options_.stream)) != 0;
  // In a job of several processes only rank 0 draws (util/cluster.h).
  active_ = options_.enabled && (options_.force || terminal) && cluster::root();
  if (options_.counter) counter_start_ = options_.counter();
}

void ProgressBar::set_note(std::string note) {
  std::lock_guard lock(mutex_);
  note_ = std::move(note);
}

ProgressBar::~ProgressBar() { finish(); }

double ProgressBar::elapsed_seconds() const { return seconds_since(start_); }

bool ProgressBar::stderr_is_terminal() { return isatty(STDERR_FILENO) != 0; }

std::string ProgressBar::format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  auto s = static_cast<long long>(std::llround(seconds));
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

void ProgressBar::update(double fraction) {
  if (!active_ || finished_.load(std::memory_order_relaxed)) return;
  if (!std::isfinite(fraction)) return;
  fraction = std::clamp(fraction, 0.0, 1.0);
  double prev = fraction_.load(std::memory_order_relaxed);
  while (fraction > prev && !fraction_.compare_exchange_weak(prev, fraction)) {
  }
  double elapsed = elapsed_seconds();
  if (elapsed < next_draw_at_.load(std::memory_order_relaxed)) return;
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || finished_ || elapsed < next_draw_at_) return;
  next_draw_at_ = elapsed + options_.min_interval_seconds;
  draw(fraction_.load(), elapsed);
}

void ProgressBar::draw(double fraction, double elapsed) {
  int width = std::max(options_.bar_width, 1);
  int filled = static_cast<int>(fraction * width);
  std::string bar(static_cast<size_t>(filled), '=');
  if (filled < width) {
    bar += '>';
    bar.append(static_cast<size_t>(width - filled - 1), ' ');
  }
  double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : -1;
  std::string line = fmt::format("\r{} [{}] {:5.1f}%  {} elapsed  ETA {}", label_, bar, 100 * fraction,
                                 format_duration(elapsed), format_duration(eta));
  if (options_.counter && elapsed > 0)
    line += fmt::format("  {:.2f} M{}/s", double(options_.counter() - counter_start_) / elapsed * 1e-6,
                        options_.counter_unit);
  if (!note_.empty()) line += "  " + note_;
  line += "  ";
  std::fputs(line.c_str(), options_.stream);
  std::fflush(options_.stream);
  ++draws_;
}

void ProgressBar::finish() {
  std::lock_guard lock(mutex_);
  if (finished_.exchange(true)) return;
  if (draws_ > 0) {
    draw(fraction_.load(), elapsed_seconds());
    std::fputc('\n', options_.stream);
    std::fflush(options_.stream);
  }
}

}  // namespace metrolux
