#pragma once
// Film: per-pixel stratified camera samples, a pixel filter, parallel over 16x16 tiles.
//
// Determinism: the random numbers of tile t in pass p come only from Rng(seed, stream(p, t)), and
// each pixel is written by exactly one tile, so the image is a function of (seed, options) only:
// bit-identical run to run and for any thread count.
//
// Stratification: spp = k*k uses a jittered k x k grid; any other spp uses n-rooks (Latin
// hypercube: stratified 1D in x and in y, the y strata shuffled).
//
// Filters are applied by filter importance sampling (the sample offset is drawn from the
// normalised filter, every sample has weight 1), so a pixel only needs its own samples:
//   box:  uniform over the pixel (radius 0.5);
//   tent: separable triangle of radius 1 pixel (width 2), wider and smoother than the box.
#include "metrolux/image/image.h"
#include "metrolux/util/rng.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

namespace metrolux {

enum class PixelFilter { box, tent };

struct FilmOptions {
  int spp = 16;                   // samples per pixel per pass (>= 1)
  int passes = 1;                 // passes without a time budget (>= 1)
  double time_budget_seconds = 0; // > 0: keep rendering passes until this much time has passed
                                  // (at least one pass; `passes` is then an upper limit if > 1)
  // > 0: keep rendering passes (at least 2; `passes` is then an upper limit) until the image's
  // estimated relative noise film_noise() is at most this (with a time budget too: whichever
  // comes first). A function of the samples only, so deterministic unlike a time budget.
  double target_noise = 0;
  uint64_t seed = 1;
  int threads = 0;                // 0: all hardware threads
  PixelFilter filter = PixelFilter::box;
  bool compute_variance = false;  // also fill FilmResult::variance_of_mean
  // Called with the fraction of the whole render done (in [0,1], non-decreasing), from worker
  // threads but never concurrently. For a time budget the fraction is of the time.
  std::function<void(double)> progress;
  // If set and true, no further pixel starts (checked before each one; a tile left unfinished
  // counts as not rendered).
  std::atomic<bool>* cancel = nullptr;
  // What a cancel in the first pass leaves in the tiles not rendered yet: 0, black; n > 0, they
  // are rendered at once with n samples per pixel (not cancellable), so the image is complete
  // (an unbiased estimate everywhere, noisier in those tiles; their variance_of_mean is then
  // only approximate). A cancel in a later pass drops that pass and keeps the earlier ones.
  int cancel_fill_spp = 0;
};

struct FilmResult {
  Image image;            // mean of the samples per pixel
  Image variance_of_mean; // per pixel and channel: sample variance / n (if compute_variance)
  int passes = 0;         // complete passes in `image`
  long long samples = 0;  // camera samples in `image` (all pixels)
  double seconds = 0;
  double noise = -1;      // film_noise of the result (-1 unless target_noise or compute_variance)
  bool cancelled = false; // a cancel came: see FilmOptions::cancel_fill_spp
  int filled_tiles = 0;   // tiles of the first pass rendered with cancel_fill_spp
};

// Relative noise of an image estimate: sqrt(mean over pixels of Var[Lum(pixel mean)] /
// (Lum(pixel mean) + 0.1 * mean Lum of the image)^2), from per-pixel sums of n samples' values
// and squares (n >= 2; otherwise +infinity). The floor keeps black pixels from dominating; a
// value of 0.02 means the typical pixel is within ~2% of its expectation (no visible grain).
double film_noise(const std::vector<Rgbd>& sum, const std::vector<Rgbd>& sum_sq, long long n);

// Radiance of one camera sample at film position (px, py) in pixels ((0,0) top-left corner),
// drawing further numbers from rng. Called concurrently from several threads.
using SampleRadianceFn = std::function<Rgb(float px, float py, Rng& rng)>;

// Renders a width x height image. Non-finite sample values are counted as 0 (and logged once).
FilmResult render_film(int width, int height, const FilmOptions& options,
                       const SampleRadianceFn& radiance);

// Offset in [-radius, radius] of a filter-importance-sampled film sample for u in [0,1).
float filter_offset(PixelFilter filter, float u);

}  // namespace metrolux
