#include "metrolux/render/film.h"

#include "metrolux/util/log.h"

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

// 0.1 * the image's mean luminance: film_noise's floor.
double noise_floor(const std::vector<Rgbd>& sum, const std::vector<uint32_t>& n) {
  double image_mean = 0;
  for (size_t i = 0; i < sum.size(); ++i) {
    const Rgbd& s = sum[i];
    if (n[i] > 0) image_mean += (kWr * s.r + kWg * s.g + kWb * s.b) / static_cast<double>(n[i]);
  }
  return 0.1 * image_mean / static_cast<double>(std::max<size_t>(1, sum.size()));
}

// Var[Lum(pixel mean)] / (Lum(pixel mean) + floor)^2 of one pixel (+inf below 2 samples).
double relative_variance_of_mean(const Rgbd& s, const Rgbd& q, uint32_t count, double floor) {
  if (count < 2) return INFINITY;
  const double ni = static_cast<double>(count), inv_n = 1.0 / ni;
  // Var of the luminance from per-channel moments ignores the channels' covariance; bound it
  // above by assuming full correlation: (sum of w_c sd_c)^2.
  auto sd = [&](double sv, double qv) {
    const double m = sv * inv_n;
    return std::sqrt(std::max(0.0, qv * inv_n - m * m) * ni / (ni - 1));
  };
  const double sd_lum = kWr * sd(s.r, q.r) + kWg * sd(s.g, q.g) + kWb * sd(s.b, q.b);
  const double mean_lum = std::max(0.0, (kWr * s.r + kWg * s.g + kWb * s.b) * inv_n);
  const double rel = sd_lum / (mean_lum + floor);
  return rel * rel * inv_n;
}

}  // namespace

double film_noise(const std::vector<Rgbd>& sum, const std::vector<Rgbd>& sum_sq, const std::vector<uint32_t>& n) {
  if (sum.empty() || sum.size() != sum_sq.size() || sum.size() != n.size()) return INFINITY;
  for (uint32_t c : n)
    if (c < 2) return INFINITY;
  const double floor = noise_floor(sum, n);
  if (!(floor > 0)) return 0.0;  // a black image is exact
  double acc = 0;
  for (size_t i = 0; i < sum.size(); ++i) acc += relative_variance_of_mean(sum[i], sum_sq[i], n[i], floor);
  return std::sqrt(acc / static_cast<double>(sum.size()));
}

FilmResult render_film(int width, int height, const FilmOptions& options, const SampleRadianceFn& radiance) {
  return render_film(width, height, options, [&radiance](float px, float py, Rng& rng, Rgb&) { return radiance(px, py, rng); });
}

FilmResult render_film(int width, int height, const FilmOptions& options, const SampleRadianceAuxFn& radiance) {
  return render_film(width, height, options,
                     [&radiance](float px, float py, Rng& rng, Rgb& a, const PixelSequence&) { return radiance(px, py, rng, a); });
}

FilmResult render_film(int width, int height, const FilmOptions& options, const SampleRadianceSeqFn& radiance) {
  using Clock = SteadyClock;
  const auto start = Clock::now();
  FilmResult result;
  if (width <= 0 || height <= 0) return result;
  const int spp = std::max(1, options.spp);
  double budget = options.time_budget_seconds;
  if (options.deadline != SteadyClock::time_point{}) {
    const double left = std::max(1e-6, std::chrono::duration<double>(options.deadline - start).count());
    budget = budget > 0 ? std::min(budget, left) : left;
  }
  const bool timed = budget > 0;
  const bool noise_target = options.target_noise > 0;
  const int max_passes = timed ? (options.passes > 1 ? options.passes : INT32_MAX)
                               : std::max(noise_target ? 2 : 1, options.passes);
  const bool with_sq = options.compute_variance || noise_target || static_cast<bool>(options.on_pass);
  const int tiles_x = (width + kTile - 1) / kTile, tiles_y = (height + kTile - 1) / kTile;
  const int tiles = tiles_x * tiles_y;
  const size_t pixel_count = static_cast<size_t>(width) * height;

  // Per pixel: sums of the samples of finished tiles, and how many samples they are.
  std::vector<Rgbd> sum(pixel_count), sum_sq(with_sq ? pixel_count : 0), aux(pixel_count);
  std::vector<uint32_t> count(pixel_count, 0);

  std::mutex progress_mutex;
  double last_progress = 0;
  std::atomic<int> tiles_done{0};
  // With a noise target, the passes the target is expected to need (noise ~ 1/sqrt(passes)),
  // re-estimated after each pass: the progress fraction is of that.
  // With adaptive, only the tiles in `active` get another pass, and the estimate is of tile-passes.
  // Until the noise is first measured (after two passes) the estimate is all max_passes passes:
  // the bar then jumps forward instead of sitting at 100% while more passes follow.
  std::atomic<double> expected_work{double(tiles) * max_passes};
  std::vector<int> active(static_cast<size_t>(tiles));
  std::iota(active.begin(), active.end(), 0);
  std::atomic<long long> nonfinite{0};
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  auto report = [&](double fraction) {
    if (!options.progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    fraction = std::clamp(fraction, last_progress, 1.0);
    last_progress = fraction;
    options.progress(fraction);
  };
  auto cancelled = [&] { return options.cancel && options.cancel->load(std::memory_order_relaxed); };
  std::atomic<bool> timed_out{false};
  // A later pass stops at the time budget (checked every pixel; the clock read is ~20 ns).
  auto out_of_time = [&](int pass) {
    if (!timed || pass == 0) return false;
    if (timed_out.load(std::memory_order_relaxed)) return true;
    if (elapsed() < budget) return false;
    timed_out = true;
    return true;
  };

  // Renders one tile with tile_spp samples per pixel and, if it finishes, adds them to the
  // per-pixel sums. Returns false (nothing added) if `abortable` and a cancel or the time
  // budget came before a pixel.
  auto render_tile = [&](int pass, int tile, int tile_spp, bool abortable) {
    const int grid = static_cast<int>(std::lround(std::sqrt(double(tile_spp))));
    const bool square = grid * grid == tile_spp;
    Rng rng(options.seed, tile_stream(pass, tile));
    const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
    const int x1 = std::min(width, x0 + kTile), y1 = std::min(height, y0 + kTile);
    std::vector<int> perm(static_cast<size_t>(tile_spp));
    Rgbd t_sum[kTile * kTile], t_sq[kTile * kTile], t_aux[kTile * kTile];
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        if (abortable && (cancelled() || out_of_time(pass))) return false;
        if (!square) {  // n-rooks: shuffle the y strata (Fisher-Yates)
          std::iota(perm.begin(), perm.end(), 0);
          for (int i = tile_spp - 1; i > 0; --i)
            std::swap(perm[i], perm[rng.uniform_int(static_cast<uint32_t>(i + 1))]);
        }
        Rgbd s_sum, s_sq, s_aux;
        // The pixel's sequence goes on where its earlier samples stopped (count is this tile's
        // to write, so reading it here is race-free).
        const size_t pixel = static_cast<size_t>(y) * width + x;
        PixelSequence seq;
        seq.key = pixel_key(options.seed, pixel);
        for (int s = 0; s < tile_spp; ++s) {
          seq.index = count[pixel] + static_cast<uint64_t>(s);
          const float jx = rng.uniform(), jy = rng.uniform();
          float ux, uy;
          if (square) {
            ux = (static_cast<float>(s % grid) + jx) / static_cast<float>(grid);
            uy = (static_cast<float>(s / grid) + jy) / static_cast<float>(grid);
          } else {
            ux = (static_cast<float>(s) + jx) / static_cast<float>(tile_spp);
            uy = (static_cast<float>(perm[s]) + jy) / static_cast<float>(tile_spp);
          }
          ux = std::min(ux, 0x1.fffffep-1f);
          uy = std::min(uy, 0x1.fffffep-1f);
          const float px = static_cast<float>(x) + 0.5f + filter_offset(options.filter, ux);
          const float py = static_cast<float>(y) + 0.5f + filter_offset(options.filter, uy);
          Rgb a{0.0f};
          Rgb L = radiance(px, py, rng, a, seq);
          if (!is_finite(L) || !is_finite(a)) {
            nonfinite.fetch_add(1, std::memory_order_relaxed);
            L = a = Rgb{0.0f};
          }
          s_sum += L;
          s_aux += a;
          if (with_sq) s_sq += L * L;
        }
        const int k = (y - y0) * kTile + (x - x0);
        t_sum[k] = s_sum;
        t_sq[k] = s_sq;
        t_aux[k] = s_aux;
      }
    }
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const int k = (y - y0) * kTile + (x - x0);
        const size_t i = static_cast<size_t>(y) * width + x;
        sum[i] += t_sum[k];
        aux[i] += t_aux[k];
        if (with_sq) sum_sq[i] += t_sq[k];
        count[i] += static_cast<uint32_t>(tile_spp);
      }
    return true;
  };

  // film_noise of one tile's pixels, with the floor of the whole image (film_noise's).
  auto tile_noise = [&](int tile, double floor) {
    const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
    const int x1 = std::min(width, x0 + kTile), y1 = std::min(height, y0 + kTile);
    double acc = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const size_t i = static_cast<size_t>(y) * width + x;
        acc += relative_variance_of_mean(sum[i], sum_sq[i], count[i], floor);
      }
    return std::sqrt(acc / double((x1 - x0) * (y1 - y0)));
  };

  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  int pass = 0;
  for (; pass < max_passes; ++pass) {
    if (out_of_time(pass)) break;
    // With a time budget the first pass is a quick complete image (1 spp), never cut.
    const int pass_spp = timed && pass == 0 ? 1 : spp;
    std::atomic<bool> pass_stopped{false};
    std::vector<char> tile_done(static_cast<size_t>(tiles), 0);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, active.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t k = r.begin(); k < r.end(); ++k) {
          const int t = active[k];
          if (pass_stopped.load(std::memory_order_relaxed) || !render_tile(pass, t, pass_spp, /*abortable=*/true)) {
            pass_stopped = true;
            return;
          }
          tile_done[static_cast<size_t>(t)] = 1;
          const int done = tiles_done.fetch_add(1) + 1;
          if (timed) {
            report(elapsed() / budget);
          } else {
            report(double(done) / expected_work.load());
          }
        }
      }, tbb::simple_partitioner());
    });
    if (pass_stopped) {
      result.cancelled = cancelled();
      result.timed_out = !result.cancelled && timed_out;
      if (pass == 0 && options.cancel_fill_spp > 0) {  // complete the image with fewer samples
        std::vector<int> missing;
        for (int t = 0; t < tiles; ++t)
          if (!tile_done[static_cast<size_t>(t)]) missing.push_back(t);
        const int fill_spp = std::min(options.cancel_fill_spp, pass_spp);
        arena.execute([&] {
          tbb::parallel_for(tbb::blocked_range<size_t>(0, missing.size(), 1),
                            [&](const tbb::blocked_range<size_t>& r) {
                              for (size_t k = r.begin(); k < r.end(); ++k) render_tile(0, missing[k], fill_spp, false);
                            },
                            tbb::simple_partitioner());
        });
        result.filled_tiles = static_cast<int>(missing.size());
      }
      ++pass;  // the partial pass's finished tiles are kept
      break;
    }
    if (options.on_pass || (noise_target && pass + 1 >= 2)) {
      const double noise = film_noise(sum, sum_sq, count);
      if (options.on_pass) {
        long long n = 0;
        for (uint32_t c : count) n += c;
        options.on_pass(noise, n);
      }
      if (noise_target && pass + 1 >= 2) {
        result.noise = noise;
        if (!options.adaptive && noise <= options.target_noise) {
          ++pass;
          break;
        }
        auto passes_needed = [&](double n) {  // noise ~ 1/sqrt(passes)
          const double need = std::ceil((pass + 1) * (n / options.target_noise) * (n / options.target_noise));
          return std::clamp(need, double(pass + 2), double(max_passes));
        };
        if (options.adaptive) {
          // Only the tiles still above the target go on (their noise against the image's floor).
          const double floor = noise_floor(sum, count);
          if (!(floor > 0)) active.clear();  // a black image is exact
          std::vector<int> still;
          double remaining = 0;
          for (int t : active) {
            const double tn = tile_noise(t, floor);
            if (!(tn <= options.target_noise)) {
              still.push_back(t);
              remaining += passes_needed(tn) - (pass + 1);
            }
          }
          active = std::move(still);
          result.active_tiles = static_cast<int>(active.size());
          if (active.empty()) {
            ++pass;
            break;
          }
          expected_work = double(tiles_done.load()) + std::max(1.0, remaining);
        } else {
          expected_work = double(tiles) * passes_needed(noise);
        }
      }
    }
  }
  result.passes = pass;
  result.timed_out = result.timed_out || timed_out;
  result.image = Image(width, height);
  result.aux = Image(width, height);
  if (options.compute_variance) result.variance_of_mean = Image(width, height);
  long long total = 0;
  for (size_t i = 0; i < pixel_count; ++i) {
    const long long n = count[i];
    total += n;
    const double inv_n = n > 0 ? 1.0 / double(n) : 0.0;
    result.image.pixels[i] = sum[i].to_rgb(inv_n);
    result.aux.pixels[i] = aux[i].to_rgb(inv_n);
    if (options.compute_variance && n > 1) {
      const Rgbd& s = sum[i];
      const Rgbd& q = sum_sq[i];
      auto var = [&](double sv, double qv) {
        const double mean = sv * inv_n;
        return static_cast<float>(std::max(0.0, (qv * inv_n - mean * mean)) * n / (n - 1) * inv_n);
      };
      result.variance_of_mean.pixels[i] = Rgb{var(s.r, q.r), var(s.g, q.g), var(s.b, q.b)};
    }
  }
  result.samples = total;
  if (with_sq) {
    const double noise = film_noise(sum, sum_sq, count);
    if (std::isfinite(noise)) result.noise = noise;
  }
  if (nonfinite > 0) log::warn("film: {} non-finite sample values counted as 0", nonfinite.load());
  result.seconds = elapsed();
  if (!result.cancelled) report(1.0);
  return result;
}

}  // namespace metrolux
