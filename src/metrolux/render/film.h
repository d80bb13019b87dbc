#pragma once
// Film: per-pixel stratified camera samples, a pixel filter, parallel over 16x16 tiles.
//
// Determinism: the random numbers of tile t in pass p come only from Rng(seed, stream(p, t)), and
// each pixel is written by exactly one tile, so the image is a function of (seed, options) only:
// bit-identical run to run and for any thread count (unless a time budget or a cancel decides
// where the rendering stops).
//
// Stratification: spp = k*k uses a jittered k x k grid; any other spp uses n-rooks (Latin
// hypercube: stratified 1D in x and in y, the y strata shuffled). The radiance function may also
// stratify its own numbers across all of a pixel's samples, over passes: PixelSequence below.
//
// Filters are applied by filter importance sampling (the sample offset is drawn from the
// normalised filter, every sample has weight 1), so a pixel only needs its own samples:
//   box:  uniform over the pixel (radius 0.5);
//   tent: separable triangle of radius 1 pixel (width 2), wider and smoother than the box.
//
// Sample counts are kept per pixel: a tile adds its samples when it is finished, so a pass that
// a time budget or a cancel stops keeps the tiles it finished (a pixel's value is the mean of its
// own samples; tiles differ by at most one pass). With a time budget the first pass is a quick
// one of 1 sample per pixel, so that a complete image exists early whatever the budget, and the
// budget is checked before every pixel: the film ends within one pixel's samples of it.
#include "metrolux/image/image.h"
#include "metrolux/math/kronecker.h"
#include "metrolux/util/rng.h"
#include "metrolux/util/timer.h"

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

namespace metrolux {

enum class PixelFilter { box, tent };

struct FilmOptions {
  int spp = 16;                   // samples per pixel per pass (>= 1)
  int passes = 1;                 // passes without a time budget (>= 1)
  double time_budget_seconds = 0; // > 0: render until this much time has passed (the first
                                  // pass at 1 spp and never cut; `passes` an upper limit if > 1)
  // If set: a time budget that ends at this instant (with time_budget_seconds too: whichever
  // comes first), for a caller whose whole run has a deadline.
  SteadyClock::time_point deadline{};
  // > 0: keep rendering passes (at least 2; `passes` is then an upper limit) until the image's
  // estimated relative noise film_noise() is at most this (with a time budget too: whichever
  // comes first). A function of the samples only, so deterministic unlike a time budget.
  double target_noise = 0;
  // With target_noise: from the third pass on, only the tiles whose own noise (film_noise over
  // the tile's pixels, with the whole image's floor) is above the target get another pass, and
  // the film ends when none is (or at `passes`): samples go where the grain is, the shadows.
  bool adaptive = false;
  uint64_t seed = 1;
  int threads = 0;                // 0: all hardware threads
  PixelFilter filter = PixelFilter::box;
  bool compute_variance = false;  // also fill FilmResult::variance_of_mean
  // Called with the fraction of the whole render done (in [0,1], non-decreasing), from worker
  // threads but never concurrently. For a time budget the fraction is of the time.
  std::function<void(double)> progress;
  // Called after every complete pass (from the calling thread) with the image's film_noise so
  // far; setting it makes the film keep the squared sums (as target_noise does).
  std::function<void(double noise, long long samples)> on_pass;
  // If set and true, no further pixel starts (checked before each one; a tile left unfinished
  // counts as not rendered).
  std::atomic<bool>* cancel = nullptr;
  // What a cancel in the first pass leaves in the tiles not rendered yet: 0, black; n > 0, they
  // are rendered at once with n samples per pixel (not cancellable), so the image is complete
  // (an unbiased estimate everywhere, noisier in those tiles; their variance_of_mean is then
  // only approximate). A cancel in a later pass keeps the tiles that pass finished.
  int cancel_fill_spp = 0;
};

struct FilmResult {
  Image image;            // mean of the samples per pixel
  Image variance_of_mean; // per pixel and channel: sample variance / n (if compute_variance)
  Image aux;              // mean of the samples' auxiliary values (render_film with an aux function)
  int passes = 0;         // passes begun and not dropped (the last one may be partial: see above)
  long long samples = 0;  // camera samples in `image` (all pixels)
  bool timed_out = false; // the time budget ended the film (possibly within a pass)
  double seconds = 0;
  double noise = -1;      // film_noise of the result (-1 unless target_noise or compute_variance)
  bool cancelled = false; // a cancel came: see FilmOptions::cancel_fill_spp
  int filled_tiles = 0;   // tiles of the first pass rendered with cancel_fill_spp
  int active_tiles = -1;  // adaptive: tiles still above the target at the end (-1: not adaptive)
};

// Relative noise of an image estimate: sqrt(mean over pixels of Var[Lum(pixel mean)] /
// (Lum(pixel mean) + 0.1 * mean Lum of the image)^2), from per-pixel sums of n[i] samples' values
// and squares (every n[i] >= 2; otherwise +infinity). The floor keeps black pixels from
// dominating; a value of 0.02 means the typical pixel is within ~2% of its expectation (no
// visible grain).
double film_noise(const std::vector<Rgbd>& sum, const std::vector<Rgbd>& sum_sq, const std::vector<uint32_t>& n);

// Radiance of one camera sample at film position (px, py) in pixels ((0,0) top-left corner),
// drawing further numbers from rng. Called concurrently from several threads.
using SampleRadianceFn = std::function<Rgb(float px, float py, Rng& rng)>;

// The same with an auxiliary value per sample (a part of the radiance the caller wants as an
// image of its own, e.g. the direct light for an AOV), from the same camera sample: aux is set
// to 0 before the call. FilmResult::aux holds its per-pixel mean.
using SampleRadianceAuxFn = std::function<Rgb(float px, float py, Rng& rng, Rgb& aux)>;

// A camera sample's place among its pixel's samples, for random numbers stratified ACROSS the
// pixel's camera samples (not only within one): `index` is the number of samples the pixel had
// before this one (over all passes: 0, 1, 2, ...; a function of the pass schedule, so
// deterministic), `key` a random number of the pixel alone (from the seed and the pixel index),
// the same for all its samples and independent between pixels. point<D>(dimension, count, k) is
// point index * count + k of the D-dimensional Kronecker sequence (math/kronecker.h) rotated by
// a shift drawn from (key, dimension): every point is uniform in [0,1)^D (an estimator fed it
// stays unbiased), the points of one pixel and one dimension are low-discrepancy together, and
// different `dimension` labels give independent rotations. `count` > 1 gives each camera sample
// `count` consecutive points (k in [0, count)), e.g. one per gather ray.
struct PixelSequence {
  uint64_t index = 0;
  uint64_t key = 0;

  template <int D>
  std::array<float, D> point(uint32_t dimension, uint32_t count = 1, uint32_t k = 0) const {
    return Kronecker<D>::point(index * count + k, shift<D>(dimension));
  }
  // The rotation of `dimension`'s sequence: point(dimension, count, k) is
  // Kronecker<D>::point(index * count + k, shift<D>(dimension)), for a caller that takes
  // several points of one dimension and would otherwise draw the shift for each.
  template <int D>
  std::array<float, D> shift(uint32_t dimension) const {
    Rng shift_rng(key, dimension);
    std::array<float, D> s{};
    for (float& c : s) c = shift_rng.uniform();
    return s;
  }
};

// The same with the sample's PixelSequence.
using SampleRadianceSeqFn = std::function<Rgb(float px, float py, Rng& rng, Rgb& aux, const PixelSequence& seq)>;

// Renders a width x height image. Non-finite sample values are counted as 0 (and logged once).
FilmResult render_film(int width, int height, const FilmOptions& options,
                       const SampleRadianceFn& radiance);
FilmResult render_film(int width, int height, const FilmOptions& options,
                       const SampleRadianceAuxFn& radiance);
FilmResult render_film(int width, int height, const FilmOptions& options,
                       const SampleRadianceSeqFn& radiance);

// Offset in [-radius, radius] of a filter-importance-sampled film sample for u in [0,1).
float filter_offset(PixelFilter filter, float u);

}  // namespace metrolux
