// Film: determinism across runs and thread counts, stratification, filters, passes, cancel,
// progress.
#include "metrolux/render/film.h"
#include "metrolux/util/error.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include <atomic>
#include <cmath>
#include <vector>

namespace metrolux {
namespace {

// A radiance that depends on the film position and on the random stream.
Rgb noisy(float px, float py, Rng& rng) {
  const float u = rng.uniform();
  return Rgb{px * 0.01f + u, py * 0.01f, u * u};
}

TEST(Film, BitIdenticalForSameSeedAndAnyThreadCount) {
  FilmOptions o;
  o.spp = 5;  // not a square: n-rooks path
  o.seed = 42;
  o.threads = 1;
  const FilmResult a = render_film(37, 21, o, noisy);  // partial edge tiles
  o.threads = 2;
  const FilmResult b = render_film(37, 21, o, noisy);
  o.threads = 0;
  const FilmResult c = render_film(37, 21, o, noisy);
  ASSERT_EQ(a.image.pixels.size(), 37u * 21u);
  EXPECT_TRUE(a.image.pixels == b.image.pixels);
  EXPECT_TRUE(a.image.pixels == c.image.pixels);
  o.seed = 43;
  const FilmResult d = render_film(37, 21, o, noisy);
  EXPECT_FALSE(a.image.pixels == d.image.pixels);
  EXPECT_EQ(a.samples, 37LL * 21 * 5);
  EXPECT_EQ(a.passes, 1);
}

// Stratified samples integrate a linear function over the pixel almost exactly: each of the
// pixel's two streams of n_k samples has its film positions stratified into n_k strata per axis
// (Owen-scrambled Sobol), so the error of the mean of px over a pixel has sd about
// sqrt(sum_k 1 / (12 n_k)) / spp, far below the 1/sqrt(12 spp) of independent samples.
TEST(Film, StratifiedSamplesCoverThePixel) {
  for (int spp : {16, 7}) {
    FilmOptions o;
    o.spp = spp;
    const FilmResult r = render_film(8, 8, o, [](float px, float py, Rng&) {
      return Rgb{px - std::floor(px), py - std::floor(py), 0.0f};
    });
    double worst = 0;
    for (const Rgb& p : r.image.pixels) worst = std::max({worst, std::abs(p.r - 0.5), std::abs(p.g - 0.5)});
    // Independent samples would have sd 1/sqrt(12 spp), a worst over 64 pixels near 2.5 times
    // that: 0.18 (spp 16) and 0.27 (spp 7), far above this bound (0.041 and 0.14).
    const double n1 = spp / 2, n0 = spp - n1;
    const double sd = std::sqrt(1.0 / (12 * n0) + 1.0 / (12 * n1)) / spp;
    EXPECT_LT(worst, 4.5 * sd) << "spp " << spp;
  }
}

TEST(Film, TentFilterSpreadsOverNeighbours) {
  // Mean offset 0, mean squared offset 1/6 for the tent of radius 1 (box: 1/12).
  double m1 = 0, m2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const float d = filter_offset(PixelFilter::tent, (i + 0.5f) / n);
    EXPECT_LE(std::abs(d), 1.0f);
    m1 += d;
    m2 += double(d) * d;
  }
  EXPECT_NEAR(m1 / n, 0.0, 1e-4);
  EXPECT_NEAR(m2 / n, 1.0 / 6, 1e-4);
  FilmOptions o;
  o.filter = PixelFilter::tent;
  o.spp = 64;
  const FilmResult r = render_film(4, 4, o, [](float px, float, Rng&) { return Rgb{px}; });
  // E[px] = x + 0.5 for the symmetric tent.
  for (int x = 0; x < 4; ++x) EXPECT_NEAR(r.image.at(x, 1).r, x + 0.5, 0.02);
}

TEST(Film, PassesAverageAndVarianceOfTheMean) {
  FilmOptions o;
  o.spp = 4;
  o.passes = 8;
  o.compute_variance = true;
  // Uniform noise: mean 0.5, variance 1/12 per sample, so the variance of a 32-sample mean is
  // 1/384 ~ 0.0026. Each pixel's variance_of_mean has one degree of freedom (the streams'
  // difference): over 4096 pixels their mean has a relative sd of sqrt(2 / 4096) = 2.2%.
  constexpr int kSize = 64, kPixels = kSize * kSize;
  const FilmResult r = render_film(kSize, kSize, o, [](float, float, Rng& rng) { return Rgb{rng.uniform()}; });
  EXPECT_EQ(r.passes, 8);
  EXPECT_EQ(r.samples, 1LL * kPixels * 32);
  double mean = 0, var = 0;
  for (size_t i = 0; i < r.image.pixels.size(); ++i) {
    mean += r.image.pixels[i].r;
    var += r.variance_of_mean.pixels[i].r;
  }
  mean /= kPixels;
  var /= kPixels;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 384 / kPixels));
  EXPECT_NEAR(var, 1.0 / 384, 0.08 / 384);
}

TEST(Film, CancelStopsAndProgressIsMonotonic) {
  std::atomic<bool> cancel{false};
  std::vector<double> seen;
  FilmOptions o;
  o.spp = 1;
  o.threads = 1;
  o.cancel = &cancel;
  o.progress = [&](double f) {
    seen.push_back(f);
    if (f >= 0.25) cancel = true;
  };
  const FilmResult r = render_film(64, 64, o, [](float, float, Rng&) { return Rgb{1.0f}; });  // 16 tiles
  EXPECT_TRUE(r.cancelled);
  ASSERT_FALSE(seen.empty());
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1]);
  EXPECT_LT(seen.back(), 1.0);
  int lit = 0;
  for (const Rgb& p : r.image.pixels) lit += p.r > 0 ? 1 : 0;
  EXPECT_EQ(lit, 4 * 256);  // the four tiles done before the cancel was seen are kept

  // Without a cancel the last report is 1.
  seen.clear();
  FilmOptions o2;
  o2.progress = [&](double f) { seen.push_back(f); };
  render_film(20, 20, o2, [](float, float, Rng&) { return Rgb{1.0f}; });
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 1.0);
}

// cancel_fill_spp: a cancel mid-pixel leaves no black tile; the filled tiles hold the mean of
// cancel_fill_spp samples (the sample value here is the sample's index within its pixel + 1, so
// a pixel's mean tells how many samples it got: (n + 1) / 2).
TEST(Film, CancelFillCompletesTheImageWithFewerSamples) {
  std::atomic<bool> cancel{false};
  std::atomic<int> calls{0};
  FilmOptions o;
  o.spp = 16;
  o.threads = 1;
  o.cancel = &cancel;
  o.cancel_fill_spp = 1;
  const FilmResult r = render_film(64, 64, o, [&](float, float, Rng&) {
    thread_local int index = 0;
    if (calls.fetch_add(1) == 16 * 256 * 3 + 5 * 16 + 7) cancel = true;  // inside tile 4, pixel 5
    index = index % 16 + 1;
    return Rgb{static_cast<float>(index)};
  });
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(r.filled_tiles, 13);
  int full = 0, filled = 0;
  for (const Rgb& p : r.image.pixels) {
    EXPECT_GT(p.r, 0.0f) << "no black pixel";
    full += p.r == 8.5f;  // mean of 1..16
    filled += p.r != 8.5f;
  }
  EXPECT_EQ(full, 3 * 256);
  EXPECT_EQ(filled, 13 * 256);
}

// A time budget: the first pass (1 spp) is never cut, so even a budget far too short for it
// gives a complete image of one sample per pixel.
TEST(Film, TimeBudgetFirstPassIsACompleteOneSampleImage) {
  FilmOptions o;
  o.spp = 16;
  o.time_budget_seconds = 1e-9;
  const FilmResult r = render_film(40, 24, o, [](float, float, Rng&) { return Rgb{1.0f}; });
  EXPECT_TRUE(r.timed_out);
  EXPECT_FALSE(r.cancelled);
  EXPECT_EQ(r.samples, 40LL * 24);
  for (const Rgb& p : r.image.pixels) EXPECT_EQ(p, Rgb{1.0f});
}

// A budget that runs out inside a later pass stops it at the next pixel (not at the end of the
// pass) and keeps the tiles that pass finished: the sample value is the pixel's sample count
// in its tile (1 in the quick pass, spp after), so every pixel's mean tells which passes it got.
TEST(Film, TimeBudgetStopsWithinAPassAndKeepsFinishedTiles) {
  std::atomic<int> calls{0};
  FilmOptions o;
  o.spp = 4;
  o.threads = 1;
  o.time_budget_seconds = 0.05;
  const int w = 64, h = 64;  // 16 tiles
  // Pass 0: w*h calls; pass 1: the budget passes during tile 5's first pixel (a 0.1 s sleep).
  const int sleep_at = w * h + 5 * 256 * 4;
  const FilmResult r = render_film(w, h, o, [&](float, float, Rng&) {
    if (calls.fetch_add(1) == sleep_at) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return Rgb{1.0f};
  });
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.passes, 2);
  // Pass 1 finished tiles 0-4 (and not tile 5, stopped at its second pixel): 5 tiles of 5
  // samples per pixel, 11 of 1.
  EXPECT_EQ(r.samples, 5LL * 256 * 5 + 11LL * 256);
  EXPECT_LE(calls.load(), sleep_at + 4);  // nothing after the pixel that ran over
  for (const Rgb& p : r.image.pixels) EXPECT_EQ(p, Rgb{1.0f});
}

// adaptive: after two passes only the tiles above the target noise get more. Left half exact
// (constant), right half noisy (mean 1, sd 0.58: ~110 samples needed for 0.05, more than the 80
// that 20 passes give): the left tiles stop at 8 samples, the right ones take all 20 passes.
TEST(Film, AdaptivePassesGoWhereTheNoiseIs) {
  FilmOptions o;
  o.spp = 4;
  o.passes = 20;
  o.target_noise = 0.05;
  o.adaptive = true;
  const FilmResult r =
      render_film(64, 16, o, [](float px, float, Rng& rng) { return px < 32 ? Rgb{1.0f} : Rgb{2.0f * rng.uniform()}; });
  EXPECT_EQ(r.samples, 2LL * 256 * 8 + 2LL * 256 * 80);
  EXPECT_EQ(r.active_tiles, 2);
  EXPECT_EQ(r.image.at(5, 5), Rgb{1.0f});
  // Without adaptive every tile gets every pass (until the whole image's noise is below 0.05).
  o.adaptive = false;
  const FilmResult all =
      render_film(64, 16, o, [](float px, float, Rng& rng) { return px < 32 ? Rgb{1.0f} : Rgb{2.0f * rng.uniform()}; });
  EXPECT_EQ(all.samples, 4LL * 256 * 4 * all.passes);
  EXPECT_EQ(all.active_tiles, -1);
}

TEST(Film, NonFiniteSamplesCountAsZero) {
  FilmOptions o;
  o.spp = 2;
  const FilmResult r = render_film(2, 2, o, [](float px, float, Rng&) { return px < 1 ? Rgb{NAN} : Rgb{1.0f}; });
  EXPECT_EQ(r.image.at(0, 0), Rgb{0.0f});
  EXPECT_EQ(r.image.at(1, 0), Rgb{1.0f});
}

}  // namespace
}  // namespace metrolux

namespace metrolux {
namespace {

// A pixel's radiance that stratified numbers integrate far better than independent ones: an
// edge across the pixel (the film position) and a light seen or hidden (a step in one of the
// pixel's sequence numbers, as the gather's emitter sample), plus independent noise.
Rgb stratified_integrand(float px, float, Rng& rng, Rgb&, const PixelSequence& seq) {
  const float edge = px - std::floor(px) < 0.4f ? 1.0f : 0.2f;
  const float light = seq.point<3>(9)[0] < 0.3f ? 2.0f : 0.0f;
  return Rgb{edge + light + 0.1f * rng.uniform(), edge, light};
}

// The noise estimate behind --image-noise and the progress bar is honest for stratified samples:
// the film's predicted noise (FilmResult::noise) and its per-pixel variance_of_mean match what
// 8 seeds measure (film_noise_across; the spread of the pixel means). The sample variance of
// independent samples (the earlier estimate) over-states the noise of this integrand at 16 spp
// about 5x (its variance 20x): it fails both checks.
TEST(Film, NoiseEstimateIsHonestForStratifiedSamples) {
  constexpr int kSize = 64, kSeeds = 8;
  std::vector<FilmResult> runs;
  double predicted2 = 0, predicted_var = 0;
  for (int k = 0; k < kSeeds; ++k) {
    FilmOptions o;
    o.spp = 4;
    o.passes = 4;
    o.seed = 300 + k;
    o.compute_variance = true;
    runs.push_back(render_film(kSize, kSize, o, stratified_integrand));
    predicted2 += runs.back().noise * runs.back().noise / kSeeds;
    for (const Rgb& v : runs.back().variance_of_mean.pixels) predicted_var += v.g / (kSeeds * kSize * kSize);
  }
  std::vector<const Image*> images;
  for (const FilmResult& r : runs) images.push_back(&r.image);
  const double measured = film_noise_across(images);
  // The variance of one pixel's mean of the edge channel (g), measured over pixels and seeds
  // (every pixel has the same expectation).
  double s = 0, q = 0;
  for (const Image* im : images)
    for (const Rgb& p : im->pixels) {
      s += p.g;
      q += double(p.g) * p.g;
    }
  const double n = double(kSeeds) * kSize * kSize;
  const double measured_var = (q - s * s / n) / (n - 1);
  std::printf("16 spp stratified: noise predicted %.4f, measured %.4f; edge variance predicted %.3g, measured %.3g\n",
              std::sqrt(predicted2), measured, predicted_var, measured_var);
  // 32k pixel terms of one degree of freedom: the ratio's sd is under 1%.
  EXPECT_NEAR(std::sqrt(predicted2) / measured, 1.0, 0.06);
  EXPECT_NEAR(predicted_var / measured_var, 1.0, 0.1);
  // And the stratification is there to see: independent samples' variance of the edge mean would
  // be 0.4 * 0.6 * 0.8^2 / 16 = 0.0096.
  EXPECT_LT(measured_var, 0.2 * 0.0096);
}

TEST(Film, NoiseAcrossNeedsTwoRendersOfOneSize) {
  const Image a(4, 4), b(4, 5);
  EXPECT_THROW(film_noise_across({&a}), Error);
  EXPECT_THROW(film_noise_across({&a, &b}), Error);
  EXPECT_EQ(film_noise_across({&a, &a}), 0.0);  // a black image is exact
}

// A noise target ends the film near the samples it needs: the last pass is shortened to the
// spp the measured convergence predicts (even, for the two streams), not a whole pass beyond.
// Uniform noise 0.5 + u: mean 1, variance 1/12, floor 0.1, so noise(n) = sqrt(1 / (12 n)) / 1.1
// reaches 0.0305 at n = 74.0; whole passes of 16 would stop at 80.
TEST(Film, NoiseTargetShortensTheLastPass) {
  FilmOptions o;
  o.spp = 16;
  o.passes = 64;
  o.seed = 5;
  o.target_noise = 0.0305;
  const FilmResult r = render_film(64, 64, o, [](float, float, Rng& rng, Rgb&) { return Rgb{0.5f + rng.uniform()}; });
  ASSERT_LE(r.noise, o.target_noise);
  const long long spp = r.samples / (64 * 64);
  EXPECT_EQ(spp % 2, 0);
  EXPECT_GE(spp, 72);
  EXPECT_LT(spp, 80);
}

}  // namespace
}  // namespace metrolux
