#include "metrolux/render/film.h"

#include "metrolux/util/cluster.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"
#include "metrolux/util/timer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <numeric>
#include <vector>

namespace metrolux {

namespace {

constexpr int kTile = 16;

uint64_t tile_stream(int pass, int tile) {
  return (static_cast<uint64_t>(pass) << 32) ^ static_cast<uint64_t>(tile) ^ 0x9e3779b97f4a7c15ULL;
}

// PixelSequence::key of a pixel: from the seed and the pixel only (not the pass or tile).
uint64_t pixel_key(uint64_t seed, size_t pixel) {
  Rng rng(seed ^ 0x5851f42d4c957f2dULL, static_cast<uint64_t>(pixel));
  return (static_cast<uint64_t>(rng.next_u32()) << 32) | rng.next_u32();
}

}  // namespace

float filter_offset(PixelFilter filter, float u) {
  switch (filter) {
    case PixelFilter::box:
      return u - 0.5f;
    case PixelFilter::tent: {
      // Inverse CDF of the triangle (1 - |x|) on [-1, 1].
      if (u < 0.5f) return -1.0f + std::sqrt(2.0f * u);
      return 1.0f - std::sqrt(2.0f - 2.0f * u);
    }
  }
  return 0.0f;
}

namespace {

constexpr double kWr = 0.2126, kWg = 0.7152, kWb = 0.0722;

double lum(const Rgbd& c) { return kWr * c.r + kWg * c.g + kWb * c.b; }

// 0.1 * the image's mean luminance: film_noise's floor.
double noise_floor(const std::vector<Rgbd>& sum, const std::vector<uint32_t>& n) {
  double image_mean = 0;
  for (size_t i = 0; i < sum.size(); ++i) {
    const Rgbd& s = sum[i];
    if (n[i] > 0) image_mean += lum(s) / static_cast<double>(n[i]);
  }
  return 0.1 * image_mean / static_cast<double>(std::max<size_t>(1, sum.size()));
}

// m0 - m1 of a pixel's two streams (film_stream_variance) from the sum of all its `count`
// samples' values and of the odd-indexed ones'.
double stream_difference(double s, double s_odd, uint32_t count) {
  const uint32_t n1 = count / 2, n0 = count - n1;
  return (s - s_odd) / n0 - s_odd / n1;
}

// Var[Lum(pixel mean)] of one pixel from its streams' sums (count >= 2). Lum is linear:
// Lum(m0) - Lum(m1) from the sums, the channels' covariance included.
double variance_of_mean_lum(const Rgbd& s, const Rgbd& s_odd, uint32_t count) {
  return film_stream_variance(stream_difference(lum(s), lum(s_odd), count), count);
}

// Var[Lum(pixel mean)] / (Lum(pixel mean) + floor)^2 of one pixel from its streams' sums (+inf
// below 2 samples).
double relative_variance_of_mean(const Rgbd& s, const Rgbd& s_odd, uint32_t count, double floor) {
  if (count < 2) return INFINITY;
  const double den = std::max(0.0, lum(s) / count) + floor;
  return variance_of_mean_lum(s, s_odd, count) / (den * den);
}

// sqrt(mean over pixels of var[i] / (max(0, mean[i]) + floor)^2), floor = 0.1 * the mean of
// mean[]: film_noise and film_noise_across from per-pixel luminance means and variances of the
// mean; 0 if the floor is not positive (a black image is exact).
double pooled_relative_noise(const std::vector<double>& mean, const std::vector<double>& var) {
  const size_t pixels = mean.size();
  double image_mean = 0;
  for (double m : mean) image_mean += m;
  const double floor = 0.1 * image_mean / static_cast<double>(std::max<size_t>(1, pixels));
  if (!(floor > 0)) return 0.0;
  double acc = 0;
  for (size_t i = 0; i < pixels; ++i) {
    const double den = std::max(0.0, mean[i]) + floor;
    acc += var[i] / (den * den);
  }
  return std::sqrt(acc / static_cast<double>(std::max<size_t>(1, pixels)));
}

}  // namespace

double film_stream_variance(double d, uint32_t n) {
  if (n < 2) return 0.0;
  // The streams' sample counts (whole numbers: stream 1 has the odd indices).
  const double n1 = static_cast<double>(n / 2), n0 = static_cast<double>(n - n / 2), nn = n;
  return d * d * (n0 / nn) * (n1 / nn);
}

double film_noise(const std::vector<Rgbd>& sum, const std::vector<Rgbd>& sum_odd, const std::vector<uint32_t>& n) {
  if (sum.empty() || sum.size() != sum_odd.size() || sum.size() != n.size()) return INFINITY;
  for (uint32_t c : n)
    if (c < 2) return INFINITY;
  std::vector<double> mean(sum.size()), var(sum.size());
  for (size_t i = 0; i < sum.size(); ++i) {
    mean[i] = lum(sum[i]) / static_cast<double>(n[i]);
    var[i] = variance_of_mean_lum(sum[i], sum_odd[i], n[i]);
  }
  return pooled_relative_noise(mean, var);
}

double film_noise_across(const std::vector<const Image*>& renders) {
  if (renders.size() < 2) fail("film_noise_across: needs at least 2 renders (got {})", renders.size());
  const size_t pixels = renders[0]->pixels.size();
  for (const Image* r : renders)
    if (r->width != renders[0]->width || r->height != renders[0]->height)
      fail("film_noise_across: renders of different sizes ({}x{} and {}x{})", r->width, r->height, renders[0]->width,
           renders[0]->height);
  const double k = static_cast<double>(renders.size());
  std::vector<double> mean(pixels, 0.0), var(pixels, 0.0);
  for (size_t i = 0; i < pixels; ++i) {
    double s = 0, q = 0;
    for (const Image* r : renders) {
      const double l = luminance(r->pixels[i]);
      s += l;
      q += l * l;
    }
    mean[i] = s / k;
    var[i] = std::max(0.0, q - s * s / k) / (k - 1);
  }
  return pooled_relative_noise(mean, var);
}

FilmResult render_film(int width, int height, const FilmOptions& options, const SampleRadianceFn& radiance) {
  return render_film(width, height, options,
                     [&radiance](float px, float py, Rng& rng, Rgb&) { return radiance(px, py, rng); });
}

FilmResult render_film(int width, int height, const FilmOptions& options, const SampleRadianceAuxFn& radiance) {
  return render_film(width, height, options, [&radiance](float px, float py, Rng& rng, Rgb& a, const PixelSequence&) {
    return radiance(px, py, rng, a);
  });
}

FilmResult render_film(int width, int height, const FilmOptions& options, const SampleRadianceSeqFn& radiance) {
  return render_film(
      width, height, options,
      [&radiance](std::span<const CameraSample> samples, Rng& rng, std::span<Rgb> L, std::span<Rgb> aux) {
        for (size_t i = 0; i < samples.size(); ++i)
          L[i] = radiance(samples[i].px, samples[i].py, rng, aux[i], samples[i].seq);
      },
      1);
}

namespace {

// One render_film call, in phases (docs/DESIGN.md §8.4): the plan (the constructor: budget, passes,
// streams, tiles), the passes (run: run_pass renders the active tiles; stop_within_pass handles a
// cancel or the budget inside one; end_after_pass measures the noise and steers the next pass),
// and the result (finish: means, variances, noise).
class FilmRender {
 public:
  FilmRender(int width, int height, const FilmOptions& options, const SampleBlockFn& radiance, size_t block_samples,
             SteadyClock::time_point start);
  FilmResult run();

 private:
  // One tile's samples in progress: its sums per pixel of the tile, and the block being filled
  // (its samples, their pixels' places in the tile, their values).
  struct TileWork {
    TileWork(uint64_t seed, uint64_t stream, size_t block) : rng(seed, stream), values(block), aux_values(block) {
      samples.reserve(block);
      slot.reserve(block);
    }
    Rng rng;
    int pass = 0;
    bool abortable = false;
    Rgbd sum[kTile * kTile], odd[kTile * kTile], aux[kTile * kTile];
    std::vector<CameraSample> samples;
    std::vector<int> slot;
    std::vector<Rgb> values, aux_values;
  };

  bool mine(int t) const { return ranks_ == 1 || t % ranks_ == my_rank_; }
  bool any_rank(bool b) const { return ranks_ > 1 ? cluster::max_over_ranks(b ? 1 : 0) != 0 : b; }
  double elapsed() const { return seconds_since(start_); }
  bool cancelled() const { return options_.cancel && options_.cancel->load(std::memory_order_relaxed); }
  void merge();
  void report(double fraction);
  bool out_of_time(int pass);
  bool flush(TileWork& w);
  bool render_tile(int pass, int tile, int tile_spp, bool abortable);
  double tile_noise(int tile, double floor) const;
  bool run_pass(tbb::task_arena& arena, int pass, int pass_spp, std::vector<char>& tile_done);
  void stop_within_pass(tbb::task_arena& arena, int pass, int pass_spp, const std::vector<char>& tile_done);
  bool end_after_pass(int pass);
  double spp_needed(double noise) const;
  bool keep_noisy_tiles();
  FilmResult finish(int passes);

  const int width_, height_;
  const FilmOptions& options_;
  const SampleBlockFn& radiance_;
  const size_t block_samples_;
  const SteadyClock::time_point start_;
  const int spp_;
  double budget_;
  bool timed_ = false, noise_target_ = false, with_streams_ = false;
  int max_passes_ = 1;
  int tiles_x_ = 0, tiles_ = 0;
  size_t pixel_count_ = 0;
  // Per pixel: sums of the samples of finished tiles (all, and stream 1's: the odd indices), and
  // how many samples they are.
  std::vector<Rgbd> sum_, sum_odd_, aux_;
  std::vector<uint32_t> count_;
  std::mutex progress_mutex_;
  double last_progress_ = 0;
  // Work in tile-samples per pixel (a tile's pass of n spp is n): done, and expected in all. With
  // a noise target, the samples the target is expected to need (noise ~ spp^-rate, the rate
  // measured from the last two estimates), re-estimated after each pass: the progress fraction
  // is of that. With adaptive, only the tiles in `active` get another pass, and the estimate is of
  // their samples. Until the noise is first measured (after two passes) the estimate is all
  // max_passes passes: the bar then jumps forward instead of sitting at 100% while more follow.
  std::atomic<long long> work_done_{0};
  std::atomic<double> expected_work_{0};
  // Samples per pixel so far (adaptive: of the tiles still active), and at most (a budget's
  // passes count instead).
  long long pixel_spp_ = 0;
  long long max_pixel_spp_ = 0;
  int next_spp_ = 0;                     // the next pass's: a noise target shortens the pass expected to be the last
  double rate_ = 0.5, prev_noise_ = -1;  // spp_needed's convergence rate, from the noise so far
  long long prev_spp_ = 0;
  std::vector<int> active_;
  std::atomic<long long> nonfinite_{0};
  // A job of several processes (util/cluster.h, docs/DESIGN.md §13): tile t belongs to rank
  // t % ranks in every pass, and only its owner renders it and keeps its pixels' sums up to
  // date; merge() gives every rank every pixel's sums from its owner (a rank-order sum in which
  // the other ranks add 0: exact), so the image, the noise and every decision below are the same
  // bits on every rank and in one process. The time budget and a cancel are agreed by all ranks
  // (any_rank) where they end a pass.
  const int ranks_ = cluster::size(), my_rank_ = cluster::rank();
  std::atomic<bool> timed_out_{false};
  FilmResult result_;
};

FilmRender::FilmRender(int width, int height, const FilmOptions& options, const SampleBlockFn& radiance,
                       size_t block_samples, SteadyClock::time_point start)
    : width_(width),
      height_(height),
      options_(options),
      radiance_(radiance),
      block_samples_(block_samples),
      start_(start),
      spp_(std::max(1, options.spp)),
      budget_(options.time_budget_seconds) {
  if (options.deadline != SteadyClock::time_point{}) {
    const double left = std::max(1e-6, std::chrono::duration<double>(options.deadline - start).count());
    budget_ = budget_ > 0 ? std::min(budget_, left) : left;
  }
  timed_ = budget_ > 0;
  noise_target_ = options.target_noise > 0;
  max_passes_ =
      timed_ ? (options.passes > 1 ? options.passes : INT32_MAX) : std::max(noise_target_ ? 2 : 1, options.passes);
  with_streams_ = options.compute_variance || noise_target_ || static_cast<bool>(options.on_pass);
  tiles_x_ = (width + kTile - 1) / kTile;
  const int tiles_y = (height + kTile - 1) / kTile;
  tiles_ = tiles_x_ * tiles_y;
  pixel_count_ = static_cast<size_t>(width) * height;
  sum_.resize(pixel_count_);
  sum_odd_.resize(with_streams_ ? pixel_count_ : 0);
  aux_.resize(pixel_count_);
  count_.assign(pixel_count_, 0);
  expected_work_ = double(tiles_) * max_passes_ * spp_;
  max_pixel_spp_ = timed_ ? INT64_MAX : static_cast<long long>(max_passes_) * spp_;
  next_spp_ = spp_;
  active_.resize(static_cast<size_t>(tiles_));
  std::iota(active_.begin(), active_.end(), 0);
}

void FilmRender::merge() {
  if (ranks_ == 1) return;
  const size_t per = with_streams_ ? 10 : 7;
  std::vector<double> buf(pixel_count_ * per, 0.0);
  for (int t = 0; t < tiles_; ++t) {
    if (!mine(t)) continue;
    const int x0 = (t % tiles_x_) * kTile, y0 = (t / tiles_x_) * kTile;
    for (int y = y0; y < std::min(height_, y0 + kTile); ++y)
      for (int x = x0; x < std::min(width_, x0 + kTile); ++x) {
        const size_t i = static_cast<size_t>(y) * width_ + x;
        double* b = &buf[i * per];
        b[0] = sum_[i].r, b[1] = sum_[i].g, b[2] = sum_[i].b;
        b[3] = aux_[i].r, b[4] = aux_[i].g, b[5] = aux_[i].b;
        b[6] = count_[i];
        if (with_streams_) b[7] = sum_odd_[i].r, b[8] = sum_odd_[i].g, b[9] = sum_odd_[i].b;
      }
  }
  cluster::sum_in_rank_order(buf);
  for (size_t i = 0; i < pixel_count_; ++i) {
    const double* b = &buf[i * per];
    sum_[i] = Rgbd{b[0], b[1], b[2]};
    aux_[i] = Rgbd{b[3], b[4], b[5]};
    count_[i] = static_cast<uint32_t>(b[6]);
    if (with_streams_) sum_odd_[i] = Rgbd{b[7], b[8], b[9]};
  }
}

void FilmRender::report(double fraction) {
  if (!options_.progress) return;
  std::lock_guard<std::mutex> lock(progress_mutex_);
  fraction = std::clamp(fraction, last_progress_, 1.0);
  last_progress_ = fraction;
  options_.progress(fraction);
}

// A later pass stops at the time budget (checked every pixel; the clock read is ~20 ns).
bool FilmRender::out_of_time(int pass) {
  if (!timed_ || pass == 0) return false;
  if (timed_out_.load(std::memory_order_relaxed)) return true;
  if (elapsed() < budget_) return false;
  timed_out_ = true;
  return true;
}

// Renders the block and adds its values to the tile's sums in sample order; false (nothing
// added) if abortable and a cancel or the time budget came first.
bool FilmRender::flush(TileWork& w) {
  if (w.samples.empty()) return true;
  if (w.abortable && (cancelled() || out_of_time(w.pass))) return false;
  const size_t m = w.samples.size();
  std::fill_n(w.values.begin(), m, Rgb{0.0f});
  std::fill_n(w.aux_values.begin(), m, Rgb{0.0f});
  radiance_(std::span<const CameraSample>(w.samples.data(), m), w.rng, std::span<Rgb>(w.values.data(), m),
            std::span<Rgb>(w.aux_values.data(), m));
  for (size_t i = 0; i < m; ++i) {
    Rgb L = w.values[i], a = w.aux_values[i];
    if (!is_finite(L) || !is_finite(a)) {
      nonfinite_.fetch_add(1, std::memory_order_relaxed);
      L = a = Rgb{0.0f};
    }
    const int k = w.slot[i];
    w.sum[k] += L;
    w.aux[k] += a;
    if (with_streams_ && w.samples[i].seq.stream() == 1) w.odd[k] += L;
  }
  w.samples.clear();
  w.slot.clear();
  return true;
}

// Renders one tile with tile_spp samples per pixel and, if it finishes, adds them to the
// per-pixel sums. Returns false (nothing added) if `abortable` and a cancel or the time
// budget came before a pixel.
bool FilmRender::render_tile(int pass, int tile, int tile_spp, bool abortable) {
  const size_t block = std::min(block_samples_, static_cast<size_t>(kTile * kTile) * static_cast<size_t>(tile_spp));
  TileWork w(options_.seed, tile_stream(pass, tile), block);
  w.pass = pass;
  w.abortable = abortable;
  const int x0 = (tile % tiles_x_) * kTile, y0 = (tile / tiles_x_) * kTile;
  const int x1 = std::min(width_, x0 + kTile), y1 = std::min(height_, y0 + kTile);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const int k = (y - y0) * kTile + (x - x0);
      w.sum[k] = w.odd[k] = w.aux[k] = Rgbd{};
      // Whole pixels to a block where they fit.
      if (w.samples.size() + static_cast<size_t>(tile_spp) > block && !flush(w)) return false;
      // The pixel's sequence goes on where its earlier samples stopped (count is this tile's
      // to write, so reading it here is race-free).
      const size_t pixel = static_cast<size_t>(y) * width_ + x;
      CameraSample c;
      c.seq.key = pixel_key(options_.seed, pixel);
      for (int s = 0; s < tile_spp; ++s) {
        c.seq.index = count_[pixel] + static_cast<uint64_t>(s);
        const auto u = c.seq.sobol_point(kSeqFilmPosition);
        c.px = static_cast<float>(x) + 0.5f + filter_offset(options_.filter, u[0]);
        c.py = static_cast<float>(y) + 0.5f + filter_offset(options_.filter, u[1]);
        w.samples.push_back(c);
        w.slot.push_back(k);
        if (w.samples.size() == block && !flush(w)) return false;
      }
    }
  }
  if (!flush(w)) return false;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const int k = (y - y0) * kTile + (x - x0);
      const size_t i = static_cast<size_t>(y) * width_ + x;
      sum_[i] += w.sum[k];
      aux_[i] += w.aux[k];
      if (with_streams_) sum_odd_[i] += w.odd[k];
      count_[i] += static_cast<uint32_t>(tile_spp);
    }
  return true;
}

// film_noise of one tile's pixels, with the floor of the whole image (film_noise's).
double FilmRender::tile_noise(int tile, double floor) const {
  const int x0 = (tile % tiles_x_) * kTile, y0 = (tile / tiles_x_) * kTile;
  const int x1 = std::min(width_, x0 + kTile), y1 = std::min(height_, y0 + kTile);
  double acc = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const size_t i = static_cast<size_t>(y) * width_ + x;
      acc += relative_variance_of_mean(sum_[i], sum_odd_[i], count_[i], floor);
    }
  return std::sqrt(acc / double((x1 - x0) * (y1 - y0)));
}

// One pass over this rank's active tiles at pass_spp; marks the tiles finished in tile_done (all
// ranks' where the pass stopped). Returns whether a cancel or the time budget stopped it (agreed
// by all ranks).
bool FilmRender::run_pass(tbb::task_arena& arena, int pass, int pass_spp, std::vector<char>& tile_done) {
  std::atomic<bool> pass_stopped{false};
  std::vector<int> my_active;
  for (int t : active_)
    if (mine(t)) my_active.push_back(t);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, my_active.size(), 1),
        [&](const tbb::blocked_range<size_t>& r) {
          for (size_t k = r.begin(); k < r.end(); ++k) {
            const int t = my_active[k];
            if (pass_stopped.load(std::memory_order_relaxed) || !render_tile(pass, t, pass_spp, /*abortable=*/true)) {
              pass_stopped = true;
              return;
            }
            tile_done[static_cast<size_t>(t)] = 1;
            // Rank 0 reports the job's progress as ranks times its own (the ranks' shares are equal).
            const long long done = (work_done_.fetch_add(pass_spp) + pass_spp) * ranks_;
            if (timed_) {
              report(elapsed() / budget_);
            } else {
              report(double(done) / expected_work_.load());
            }
          }
        },
        tbb::simple_partitioner());
  });
  if (ranks_ > 1) {  // the ranks' verdicts on the pass, and the tiles any rank finished
    pass_stopped = any_rank(pass_stopped);
    if (pass_stopped) {
      if (any_rank(timed_out_)) timed_out_ = true;
      const bool any_cancel = any_rank(cancelled());
      if (any_cancel && options_.cancel) options_.cancel->store(true);
      std::vector<double> done(tile_done.begin(), tile_done.end());
      cluster::sum_in_rank_order(done);
      for (int t = 0; t < tiles_; ++t) tile_done[static_cast<size_t>(t)] = done[static_cast<size_t>(t)] > 0;
    }
  }
  return pass_stopped;
}

// A pass that a cancel or the budget stopped: why, and (first pass, cancel_fill_spp) the tiles it
// left, rendered at once with fewer samples.
void FilmRender::stop_within_pass(tbb::task_arena& arena, int pass, int pass_spp, const std::vector<char>& tile_done) {
  result_.cancelled = cancelled();
  result_.timed_out = !result_.cancelled && timed_out_;
  if (pass != 0 || options_.cancel_fill_spp <= 0) return;
  std::vector<int> missing;
  int missing_count = 0;
  for (int t = 0; t < tiles_; ++t)
    if (!tile_done[static_cast<size_t>(t)]) {
      ++missing_count;
      if (mine(t)) missing.push_back(t);
    }
  const int fill_spp = std::min(options_.cancel_fill_spp, pass_spp);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, missing.size(), 1),
        [&](const tbb::blocked_range<size_t>& r) {
          for (size_t k = r.begin(); k < r.end(); ++k) render_tile(0, missing[k], fill_spp, false);
        },
        tbb::simple_partitioner());
  });
  result_.filled_tiles = missing_count;
}

// Samples per pixel expected to bring noise n (now, at pixel_spp) to the target.
double FilmRender::spp_needed(double n) const {
  const double need = std::ceil(double(pixel_spp_) * std::pow(n / options_.target_noise, 1.0 / rate_));
  return std::clamp(need, double(pixel_spp_ + 1), double(max_pixel_spp_));
}

// Adaptive: only the tiles still above the target go on (their noise against the image's
// floor). Returns whether none is left (the film ends).
bool FilmRender::keep_noisy_tiles() {
  const double floor = noise_floor(sum_, count_);
  if (!(floor > 0)) active_.clear();  // a black image is exact
  std::vector<int> still;
  double remaining = 0;
  for (int t : active_) {
    const double tn = tile_noise(t, floor);
    if (!(tn <= options_.target_noise)) {
      still.push_back(t);
      remaining += spp_needed(tn) - double(pixel_spp_);
    }
  }
  active_ = std::move(still);
  result_.active_tiles = static_cast<int>(active_.size());
  if (active_.empty()) return true;
  expected_work_ = double(work_done_.load()) + std::max(1.0, remaining);
  return false;
}

// After a complete pass (with on_pass or a noise target): the noise so far, told to on_pass, and
// with a noise target the steering of the next pass. Returns whether the film ends here.
bool FilmRender::end_after_pass(int pass) {
  merge();
  const double noise = film_noise(sum_, sum_odd_, count_);
  if (options_.on_pass) {
    long long n = 0;
    for (uint32_t c : count_) n += c;
    options_.on_pass(noise, n);
  }
  // After the first pass the film does not stop yet, but its noise (measurable from 2
  // samples a pixel, one per stream) already sets the progress fraction (at the rate of
  // independent samples) and the first point of the measured rate.
  if (noise_target_ && pass == 0 && std::isfinite(noise) && noise > 0) {
    expected_work_ =
        double(tiles_) * std::clamp(std::ceil(double(pixel_spp_) * std::pow(noise / options_.target_noise, 2.0)),
                                    double(2 * pixel_spp_), double(max_pixel_spp_));
    prev_noise_ = noise;
    prev_spp_ = pixel_spp_;
  }
  if (!noise_target_ || pass + 1 < 2) return false;
  result_.noise = noise;
  if (!options_.adaptive && noise <= options_.target_noise) return true;
  // The rate noise ~ spp^-rate: 1/2 for independent samples, faster for stratified ones;
  // measured between the last two whole-image estimates (clamped to [1/2, 1]).
  const bool whole = static_cast<int>(active_.size()) == tiles_;
  if (prev_noise_ > 0 && noise > 0 && whole)
    rate_ = std::clamp(std::log(prev_noise_ / noise) / std::log(double(pixel_spp_) / double(prev_spp_)), 0.5, 1.0);
  if (whole) {
    prev_noise_ = noise;
    prev_spp_ = pixel_spp_;
  }
  if (options_.adaptive) return keep_noisy_tiles();
  // The next pass is shortened to what the target is expected to need (a multiple of
  // the streams, so that they stay equal): the film ends near the target's spp, not up
  // to a pass of spp beyond it.
  const double need = spp_needed(noise);
  const long long rest = static_cast<long long>(need) - pixel_spp_;
  const long long even = (rest + kPixelStreams - 1) / kPixelStreams * kPixelStreams;
  next_spp_ = static_cast<int>(std::clamp<long long>(even, 1, spp_));
  expected_work_ = double(tiles_) * need;
  return false;
}

FilmResult FilmRender::run() {
  tbb::task_arena arena(options_.threads > 0 ? options_.threads : tbb::task_arena::automatic);
  int pass = 0;
  for (; pass < max_passes_ && pixel_spp_ < max_pixel_spp_; ++pass) {
    if (any_rank(out_of_time(pass))) {
      timed_out_ = true;
      break;
    }
    // With a time budget the first pass is a quick complete image (1 spp), never cut.
    const int pass_spp = timed_ && pass == 0 ? 1 : next_spp_;
    std::vector<char> tile_done(static_cast<size_t>(tiles_), 0);
    if (run_pass(arena, pass, pass_spp, tile_done)) {
      stop_within_pass(arena, pass, pass_spp, tile_done);
      ++pass;  // the partial pass's finished tiles are kept
      break;
    }
    pixel_spp_ += pass_spp;
    if ((options_.on_pass || noise_target_) && end_after_pass(pass)) {
      ++pass;
      break;
    }
  }
  merge();
  return finish(pass);
}

// The means per pixel, their variances and the film's noise.
FilmResult FilmRender::finish(int passes) {
  FilmResult& result = result_;
  result.passes = passes;
  result.timed_out = result.timed_out || timed_out_;
  result.image = Image(width_, height_);
  result.aux = Image(width_, height_);
  if (options_.compute_variance) {
    result.variance_of_mean = Image(width_, height_);
    result.stream_difference = Image(width_, height_);
  }
  long long total = 0;
  for (size_t i = 0; i < pixel_count_; ++i) {
    const long long n = count_[i];
    total += n;
    const double inv_n = n > 0 ? 1.0 / double(n) : 0.0;
    result.image.pixels[i] = sum_[i].to_rgb(inv_n);
    result.aux.pixels[i] = aux_[i].to_rgb(inv_n);
    if (options_.compute_variance && n > 1) {
      const Rgbd& s = sum_[i];
      const Rgbd& o = sum_odd_[i];
      const uint32_t c = count_[i];
      auto var = [&](double sv, double ov) {
        return static_cast<float>(film_stream_variance(stream_difference(sv, ov, c), c));
      };
      result.variance_of_mean.pixels[i] = Rgb{var(s.r, o.r), var(s.g, o.g), var(s.b, o.b)};
      // film_stream_variance(d, n) = d^2 n0 n1 / n^2: the signed root of the same.
      const double n1 = static_cast<double>(c / 2), n0 = static_cast<double>(c - c / 2);
      const double scale = std::sqrt(n0 * n1) / double(c);
      auto half = [&](double sv, double ov) { return static_cast<float>(stream_difference(sv, ov, c) * scale); };
      result.stream_difference.pixels[i] = Rgb{half(s.r, o.r), half(s.g, o.g), half(s.b, o.b)};
    }
  }
  result.samples = total;
  if (with_streams_) {
    const double noise = film_noise(sum_, sum_odd_, count_);
    if (std::isfinite(noise)) result.noise = noise;
  }
  if (nonfinite_ > 0) log::warn("film: {} non-finite sample values counted as 0", nonfinite_.load());
  result.seconds = elapsed();
  if (!result.cancelled) report(1.0);
  return std::move(result_);
}

}  // namespace

FilmResult render_film(int width, int height, const FilmOptions& options, const SampleBlockFn& radiance,
                       size_t block_samples) {
  const auto start = SteadyClock::now();
  if (width <= 0 || height <= 0) return {};
  return FilmRender(width, height, options, radiance, std::max<size_t>(1, block_samples), start).run();
}

}  // namespace metrolux
