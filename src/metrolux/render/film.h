#pragma once
// Film: per-pixel stratified camera samples, a pixel filter, parallel over 16x16 tiles.
//
// Determinism: the random numbers of tile t in pass p come only from Rng(seed, stream(p, t)), and
// each pixel is written by exactly one tile, so the image is a function of (seed, options) only:
// bit-identical run to run and for any thread count (unless a time budget or a cancel decides
// where the rendering stops).
//
// Stratification: every camera sample's film position (PixelSequence::sobol_point) and any
// numbers the radiance function draws from PixelSequence below come from its pixel's
// low-discrepancy sequences, which go on over passes. A pixel's samples form kPixelStreams
// interleaved streams (sample index i belongs to stream i % kPixelStreams), each with its own
// random scramble or rotation: each stream is stratified within itself, the streams are
// independent of each other. The noise estimates below (film_noise, variance_of_mean) come from
// the spread of the streams' means, so they see the stratification's gain, which the sample
// variance (an estimate for independent samples) does not: with stratified samples it
// over-states the variance of the mean (1.6x the noise of the default cornell at 20 spp). The
// price: two streams of n/2 samples are stratified less than one of n (cornell at 512x512 and
// 16 spp: 1.2x the variance of one stream; README).
//
// Noise target: after each pass the film estimates its noise (for the progress fraction from
// the first pass on), from the second on stops at the target, and otherwise projects the samples per pixel the target
// needs from the convergence rate it measured (noise ~ spp^-rate between its last two estimates, 1/2 for independent
// samples, up to 1); the next pass is cut to that (even, so the streams stay equal), so the film
// ends near the spp the target needs, and the progress fraction is of that projection.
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
// budget (and a cancel) is checked before every block of camera samples (below; for a
// per-sample radiance function, before every sample): the film ends within one block of it.
//
// Blocks (render_film with a SampleBlockFn): a tile's camera samples, in their order (pixel by
// pixel in rows, each pixel's samples in index order), go to the radiance function in blocks of
// whole pixels, up to block_samples samples (a pixel with more samples than that is split into
// blocks of block_samples), so that it can cast their rays together (the image pass's waves,
// docs/DESIGN.md §8.6). It draws from the tile's rng in the samples' order as a per-sample
// function would; the samples' values are summed per pixel in that order, so a block function
// that computes what a per-sample one does gives the same image bit for bit.
#include "metrolux/image/image.h"
#include "metrolux/math/kronecker.h"
#include "metrolux/math/sobol.h"
#include "metrolux/util/rng.h"
#include "metrolux/util/timer.h"

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace metrolux {

enum class PixelFilter { box, tent };

struct FilmOptions {
  int spp = 16;                    // samples per pixel per pass (>= 1)
  int passes = 1;                  // passes without a time budget (>= 1)
  double time_budget_seconds = 0;  // > 0: render until this much time has passed (the first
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
  int threads = 0;  // 0: all hardware threads
  PixelFilter filter = PixelFilter::box;
  bool compute_variance = false;  // also fill FilmResult::variance_of_mean
  // Called with the fraction of the whole render done (in [0,1], non-decreasing), from worker
  // threads but never concurrently. For a time budget the fraction is of the time.
  std::function<void(double)> progress;
  // Called after every complete pass (from the calling thread) with the image's film_noise so
  // far; setting it makes the film keep the streams' sums (as target_noise does).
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
  Image image;  // mean of the samples per pixel
  // Per pixel and channel (if compute_variance): an unbiased estimate of the variance of the
  // pixel's mean from its two streams' means (film_stream_variance): one degree of freedom per
  // pixel, so noisy pixel by pixel and meant to be summed over many pixels (a block, the image).
  Image variance_of_mean;
  // Per pixel and channel (if compute_variance): the signed half-difference of the two streams,
  // (m0 - m1) * sqrt(n0 n1) / n (0 below 2 samples), whose square is variance_of_mean. A linear
  // filter of the image (a denoiser's, image/denoise.h) applied to it with the same weights gives
  // the same kind of estimate of the filtered image's variance, the correlation it introduces
  // included (which a sum of w^2 variance_of_mean leaves out).
  Image stream_difference;
  Image aux;               // mean of the samples' auxiliary values (render_film with an aux function)
  int passes = 0;          // passes begun and not dropped (the last one may be partial: see above)
  long long samples = 0;   // camera samples in `image` (all pixels)
  bool timed_out = false;  // the time budget ended the film (possibly within a pass)
  double seconds = 0;
  double noise = -1;       // film_noise of the result (-1 unless target_noise or compute_variance)
  bool cancelled = false;  // a cancel came: see FilmOptions::cancel_fill_spp
  int filled_tiles = 0;    // tiles of the first pass rendered with cancel_fill_spp
  int active_tiles = -1;   // adaptive: tiles still above the target at the end (-1: not adaptive)
};

// The interleaved independent streams of a pixel's samples (see the top of this file).
inline constexpr uint32_t kPixelStreams = 2;

// Variance of the mean of n samples made of two independent streams, stream 0 (samples with an
// even index: n - n/2 of them, mean m0) and stream 1 (odd: n/2, mean m1), each stratified within
// itself and unbiased for the same expectation: E[(m0 - m1)^2] = V0 + V1, and the pixel mean
// (n0 m0 + n1 m1) / n has variance (n0^2 V0 + n1^2 V1) / n^2; both are met, for independent
// samples exactly (V = sigma^2 / n_k) and for equal counts whatever the V_k, by
//   Var[mean] ~ (m0 - m1)^2 * n0 * n1 / n^2
// (= (m0 - m1)^2 / 4 for n0 = n1). `d` is m0 - m1; returns 0 if n < 2.
double film_stream_variance(double d, uint32_t n);

// Relative noise of an image estimate: sqrt(mean over pixels of Var[Lum(pixel mean)] /
// (Lum(pixel mean) + 0.1 * mean Lum of the image)^2), Var from film_stream_variance of the
// luminance, from per-pixel sums of all n[i] samples' values (`sum`) and of the odd-indexed
// samples' (stream 1, `sum_odd`) (every n[i] >= 2; otherwise +infinity). The floor keeps black
// pixels from dominating; a value of 0.02 means the typical pixel is within ~2% of its
// expectation (no visible grain). Pooled over many pixels it is accurate although each pixel's
// term has one degree of freedom.
double film_noise(const std::vector<Rgbd>& sum, const std::vector<Rgbd>& sum_odd, const std::vector<uint32_t>& n);

// film_noise's counterpart measured from K >= 2 independent renders of one image (each an
// estimate of the same expectation, e.g. different seeds): sqrt(mean over pixels of the sample
// variance across the renders of Lum(pixel) / (Lum(pixel's mean over renders) + floor)^2),
// floor 0.1 * the mean render's mean luminance. Its square's expectation is the mean of the
// renders' film_noise^2 when film_noise is honest. Throws metrolux::Error if K < 2 or the sizes
// differ.
double film_noise_across(const std::vector<const Image*>& renders);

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
// the same for all its samples and independent between pixels. The sample belongs to stream
// index % kPixelStreams, as its index / kPixelStreams-th sample. point<D>(dimension, count, k)
// is point (index / kPixelStreams) * count + k of the D-dimensional Kronecker sequence
// (math/kronecker.h) rotated by a shift drawn from (key, dimension, stream): every point is
// uniform in [0,1)^D (an estimator fed it stays unbiased), the points of one pixel, stream and
// dimension are low-discrepancy together, and different streams or `dimension` labels give
// independent rotations (so the streams are independent estimates: film_stream_variance).
// `count` > 1 gives each camera sample `count` consecutive points (k in [0, count)), e.g. one
// per gather ray.
struct PixelSequence {
  uint64_t index = 0;
  uint64_t key = 0;

  uint32_t stream() const { return static_cast<uint32_t>(index % kPixelStreams); }

  template <int D>
  std::array<float, D> point(uint32_t dimension, uint32_t count = 1, uint32_t k = 0) const {
    return Kronecker<D>::point(stream_index() * count + k, shift<D>(dimension));
  }
  // The sample's index within its stream (the point index of its stream's sequences).
  uint64_t stream_index() const { return index / kPixelStreams; }
  // The rotation of `dimension`'s sequence in this sample's stream: point(dimension, count, k) is
  // Kronecker<D>::point(stream_index() * count + k, shift<D>(dimension)), for a caller that takes
  // several points of one dimension and would otherwise draw the shift for each.
  template <int D>
  std::array<float, D> shift(uint32_t dimension) const {
    Rng shift_rng(key, static_cast<uint64_t>(dimension) * kPixelStreams + stream());
    std::array<float, D> s{};
    for (float& c : s) c = shift_rng.uniform();
    return s;
  }

  // Point index / kPixelStreams of the stream's Owen-scrambled 2D Sobol sequence
  // (math/sobol.h), the scrambles drawn from (key, dimension, stream): uniform in [0,1)^2, and
  // for a stream's first 2^k samples exactly one in each of 2^k strata per axis (and in 2D):
  // the film position, whose 1D strata matter at edges, where the R2 sequence above spreads a
  // few points much less evenly along each axis.
  std::array<float, 2> sobol_point(uint32_t dimension) const {
    Rng seed_rng(key, static_cast<uint64_t>(dimension) * kPixelStreams + stream());
    const uint32_t sx = seed_rng.next_u32(), sy = seed_rng.next_u32();
    return owen_sobol_2d(static_cast<uint32_t>(stream_index()), {sx, sy});
  }
};

// PixelSequence dimension label of the film position (render/gather.h has the gather's).
inline constexpr uint32_t kSeqFilmPosition = 0;

// The same with the sample's PixelSequence.
using SampleRadianceSeqFn = std::function<Rgb(float px, float py, Rng& rng, Rgb& aux, const PixelSequence& seq)>;

// One camera sample of a block: its film position in pixels and its place in its pixel.
struct CameraSample {
  float px = 0, py = 0;
  PixelSequence seq;
};
// The radiance of each of a block's camera samples: L[i] and aux[i] (both 0 on entry) for
// samples[i] (the spans have one size). Called concurrently for different tiles.
using SampleBlockFn =
    std::function<void(std::span<const CameraSample> samples, Rng& rng, std::span<Rgb> L, std::span<Rgb> aux)>;

// Renders a width x height image. Non-finite sample values are counted as 0 (and logged once).
FilmResult render_film(int width, int height, const FilmOptions& options, const SampleRadianceFn& radiance);
FilmResult render_film(int width, int height, const FilmOptions& options, const SampleRadianceAuxFn& radiance);
FilmResult render_film(int width, int height, const FilmOptions& options, const SampleRadianceSeqFn& radiance);
// The same in blocks of up to block_samples (>= 1) camera samples (see Blocks above).
FilmResult render_film(int width, int height, const FilmOptions& options, const SampleBlockFn& radiance,
                       size_t block_samples);

// Offset in [-radius, radius] of a filter-importance-sampled film sample for u in [0,1).
float filter_offset(PixelFilter filter, float u);

}  // namespace metrolux
