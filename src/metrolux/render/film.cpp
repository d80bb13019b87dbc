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

struct PixelSums {
  std::vector<Rgbd> sum, sum_sq;
};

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

double film_noise(const std::vector<Rgbd>& sum, const std::vector<Rgbd>& sum_sq, long long n) {
  if (n < 2 || sum.empty() || sum.size() != sum_sq.size()) return INFINITY;
  const double wr = 0.2126, wg = 0.7152, wb = 0.0722, inv_n = 1.0 / static_cast<double>(n);
  double image_mean = 0;
  for (const Rgbd& s : sum) image_mean += (wr * s.r + wg * s.g + wb * s.b) * inv_n;
  image_mean /= static_cast<double>(sum.size());
  const double floor = 0.1 * image_mean;
  if (!(floor > 0)) return 0.0;  // a black image is exact
  double acc = 0;
  for (size_t i = 0; i < sum.size(); ++i) {
    const Rgbd& s = sum[i];
    const Rgbd& q = sum_sq[i];
    // Var of the luminance from per-channel moments ignores the channels' covariance; bound it
    // above by assuming full correlation: (sum of w_c sd_c)^2.
    auto sd = [&](double sv, double qv) {
      const double m = sv * inv_n;
      return std::sqrt(std::max(0.0, qv * inv_n - m * m) * static_cast<double>(n) / static_cast<double>(n - 1));
    };
    const double sd_lum = wr * sd(s.r, q.r) + wg * sd(s.g, q.g) + wb * sd(s.b, q.b);
    const double mean_lum = std::max(0.0, (wr * s.r + wg * s.g + wb * s.b) * inv_n);
    const double rel = sd_lum / (mean_lum + floor);
    acc += rel * rel * inv_n;
  }
  return std::sqrt(acc / static_cast<double>(sum.size()));
}

FilmResult render_film(int width, int height, const FilmOptions& options,
                       const SampleRadianceFn& radiance) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  FilmResult result;
  if (width <= 0 || height <= 0) return result;
  const int spp = std::max(1, options.spp);
  const bool timed = options.time_budget_seconds > 0;
  const bool noise_target = options.target_noise > 0;
  const int max_passes = timed ? (options.passes > 1 ? options.passes : INT32_MAX)
                               : std::max(noise_target ? 2 : 1, options.passes);
  const bool with_sq = options.compute_variance || noise_target;
  const int tiles_x = (width + kTile - 1) / kTile, tiles_y = (height + kTile - 1) / kTile;
  const int tiles = tiles_x * tiles_y;
  const size_t pixel_count = static_cast<size_t>(width) * height;

  PixelSums total;
  total.sum.assign(pixel_count, Rgbd{});
  if (with_sq) total.sum_sq.assign(pixel_count, Rgbd{});
  PixelSums pass_sums = total;

  std::mutex progress_mutex;
  double last_progress = 0;
  std::atomic<int> tiles_done{0};
  // With a noise target, the passes the target is expected to need (noise ~ 1/sqrt(passes)),
  // re-estimated after each pass: the progress fraction is of that.
  std::atomic<int> expected_passes{noise_target ? std::min(max_passes, 2) : max_passes};
  std::atomic<long long> nonfinite{0};
  auto report = [&](double fraction) {
    if (!options.progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    fraction = std::clamp(fraction, last_progress, 1.0);
    last_progress = fraction;
    options.progress(fraction);
  };
  auto cancelled = [&] { return options.cancel && options.cancel->load(std::memory_order_relaxed); };

  // Renders one tile with tile_spp samples per pixel into pass_sums, scaled to spp samples (so
  // that the final division by the sample count gives the mean of the tile_spp samples).
  // Returns false (the tile unfinished) if `abortable` and a cancel came before a pixel.
  auto render_tile = [&](int pass, int tile, int tile_spp, bool abortable) {
    const int grid = static_cast<int>(std::lround(std::sqrt(double(tile_spp))));
    const bool square = grid * grid == tile_spp;
    const double scale = double(spp) / double(tile_spp);
    Rng rng(options.seed, tile_stream(pass, tile));
    const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
    const int x1 = std::min(width, x0 + kTile), y1 = std::min(height, y0 + kTile);
    std::vector<int> perm(static_cast<size_t>(tile_spp));
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        if (abortable && cancelled()) return false;
        if (!square) {  // n-rooks: shuffle the y strata (Fisher-Yates)
          std::iota(perm.begin(), perm.end(), 0);
          for (int i = tile_spp - 1; i > 0; --i)
            std::swap(perm[i], perm[rng.uniform_int(static_cast<uint32_t>(i + 1))]);
        }
        Rgbd sum, sum_sq;
        for (int s = 0; s < tile_spp; ++s) {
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
          Rgb L = radiance(px, py, rng);
          if (!is_finite(L)) {
            nonfinite.fetch_add(1, std::memory_order_relaxed);
            L = Rgb{0.0f};
          }
          sum += L;
          if (with_sq) sum_sq += L * L;
        }
        if (tile_spp != spp) {
          sum *= scale;
          sum_sq *= scale;
        }
        const size_t i = static_cast<size_t>(y) * width + x;
        pass_sums.sum[i] = sum;
        if (with_sq) pass_sums.sum_sq[i] = sum_sq;
      }
    }
    return true;
  };

  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  int pass = 0;
  for (; pass < max_passes; ++pass) {
    if (timed && pass > 0) {
      const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      if (elapsed >= options.time_budget_seconds) break;
    }
    for (auto& v : pass_sums.sum) v = Rgbd{};
    for (auto& v : pass_sums.sum_sq) v = Rgbd{};
    std::atomic<bool> pass_cancelled{false};
    std::vector<char> tile_done(static_cast<size_t>(tiles), 0);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1), [&](const tbb::blocked_range<int>& r) {
        for (int t = r.begin(); t < r.end(); ++t) {
          if (cancelled()) {
            pass_cancelled = true;
            return;
          }
          if (!render_tile(pass, t, spp, /*abortable=*/true)) {
            pass_cancelled = true;
            return;
          }
          tile_done[static_cast<size_t>(t)] = 1;
          const int done = tiles_done.fetch_add(1) + 1;
          if (timed) {
            const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
            report(elapsed / options.time_budget_seconds);
          } else {
            report(double(done) / (double(tiles) * expected_passes.load()));
          }
        }
      }, tbb::simple_partitioner());
    });
    if (pass_cancelled) {
      result.cancelled = true;
      if (pass == 0) {  // keep the tiles that were finished: nothing better exists
        if (options.cancel_fill_spp > 0) {
          std::vector<int> missing;
          for (int t = 0; t < tiles; ++t)
            if (!tile_done[static_cast<size_t>(t)]) missing.push_back(t);
          const int fill_spp = std::min(options.cancel_fill_spp, spp);
          arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<size_t>(0, missing.size(), 1),
                              [&](const tbb::blocked_range<size_t>& r) {
                                for (size_t k = r.begin(); k < r.end(); ++k) render_tile(0, missing[k], fill_spp, false);
                              },
                              tbb::simple_partitioner());
          });
          result.filled_tiles = static_cast<int>(missing.size());
        }
        total = pass_sums;
        pass = 1;
      }
      break;
    }
    for (size_t i = 0; i < pixel_count; ++i) total.sum[i] += pass_sums.sum[i];
    if (with_sq)
      for (size_t i = 0; i < pixel_count; ++i) total.sum_sq[i] += pass_sums.sum_sq[i];
    if (noise_target && pass + 1 >= 2) {
      const double noise = film_noise(total.sum, total.sum_sq, static_cast<long long>(spp) * (pass + 1));
      result.noise = noise;
      if (noise <= options.target_noise) {
        ++pass;
        break;
      }
      const double need = std::ceil((pass + 1) * (noise / options.target_noise) * (noise / options.target_noise));
      expected_passes = static_cast<int>(std::clamp(need, double(pass + 2), double(max_passes)));
    }
  }
  result.passes = pass;
  const long long n = static_cast<long long>(spp) * pass;
  result.samples = n * static_cast<long long>(pixel_count);
  result.image = Image(width, height);
  if (options.compute_variance) result.variance_of_mean = Image(width, height);
  const double inv_n = n > 0 ? 1.0 / double(n) : 0.0;
  for (size_t i = 0; i < pixel_count; ++i) {
    result.image.pixels[i] = total.sum[i].to_rgb(inv_n);
    if (options.compute_variance && n > 1) {
      const Rgbd& s = total.sum[i];
      const Rgbd& q = total.sum_sq[i];
      auto var = [&](double sv, double qv) {
        const double mean = sv * inv_n;
        return static_cast<float>(std::max(0.0, (qv * inv_n - mean * mean)) * n / (n - 1) * inv_n);
      };
      result.variance_of_mean.pixels[i] = Rgb{var(s.r, q.r), var(s.g, q.g), var(s.b, q.b)};
    }
  }
  if (with_sq && n > 1) result.noise = film_noise(total.sum, total.sum_sq, n);
  if (nonfinite > 0) log::warn("film: {} non-finite sample values counted as 0", nonfinite.load());
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (!result.cancelled) report(1.0);
  return result;
}

}  // namespace metrolux
