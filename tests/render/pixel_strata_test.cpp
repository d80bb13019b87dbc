// Random numbers stratified across a pixel's camera samples (render/film.h PixelSequence,
// render/gather.h seq): the film hands every sample its index in its pixel over all passes and a
// per-pixel key; the gather's emitter sample and gather rays fed from the pixel's sequences keep
// the mean of independent numbers (unbiased) and lower the variance of a pixel's mean in a
// penumbra, where the visibility of the light is what the numbers decide.
#include "metrolux/render/film.h"
#include "metrolux/render/gather.h"

#include "render_test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <mutex>
#include <set>

namespace metrolux {
namespace {

TEST(PixelStrata, FilmIndexCountsThePixelsSamplesOverPasses) {
  FilmOptions o;
  o.spp = 3;
  o.passes = 4;
  o.threads = 2;
  constexpr int kW = 37, kH = 21;  // partial edge tiles
  std::mutex m;
  std::map<int, std::multiset<uint64_t>> indices;
  std::map<int, std::set<uint64_t>> keys;
  render_film(kW, kH, o, [&](float px, float py, Rng&, Rgb&, const PixelSequence& seq) {
    const int pixel = static_cast<int>(py) * kW + static_cast<int>(px);
    std::lock_guard<std::mutex> lock(m);
    indices[pixel].insert(seq.index);
    keys[pixel].insert(seq.key);
    return Rgb{1.0f};
  });
  ASSERT_EQ(indices.size(), size_t(kW * kH));
  std::set<uint64_t> all_keys;
  for (auto& [pixel, idx] : indices) {
    std::multiset<uint64_t> expected;
    for (uint64_t i = 0; i < 12; ++i) expected.insert(i);
    EXPECT_EQ(idx, expected) << "pixel " << pixel;           // 0..11, each once
    ASSERT_EQ(keys[pixel].size(), 1u) << "pixel " << pixel;  // one key per pixel
    all_keys.insert(*keys[pixel].begin());
  }
  EXPECT_EQ(all_keys.size(), size_t(kW * kH));  // and a different one for every pixel
}

// Floor under a square light, half of the light hidden from the origin by a black screen at
// half height over x < 0: the origin is in the middle of the screen's penumbra.
// A glossy floor (Phong) makes the lobe choice, the gather rays' first number, matter too.
Scene penumbra_scene(bool glossy_floor = false) {
  Material floor = test::diffuse(Rgb{0.7f});
  if (glossy_floor) floor = Material{.name = "glossy", .kd = Rgb{0.3f}, .ks = Rgb{0.5f}, .exponent = 30.0f};
  Scene s = test::floor_under_square_light(floor, Rgb{5.0f}, 1.0f, 2.0f);
  const auto black = static_cast<uint32_t>(s.materials.size());
  s.materials.push_back(test::diffuse(Rgb{0.0f}));
  test::add_quad(s.mesh, {-3, -3, 1}, {0, -3, 1}, {0, 3, 1}, {-3, 3, 1}, black);
  return s;
}

struct PixelMoments {
  double mean = 0, var = 0;  // of the luminance of a pixel's mean
};

// kPixels independent pixels of kSpp camera samples at the floor's origin, each sample the gather
// (no stop: a path tracer with 4 stratified BRDF rays) with or without the pixel's sequences.
PixelMoments pixel_moments(const PathTracer& tracer, const SurfacePoint& x, Vec3 wo, bool strata, uint64_t seed) {
  constexpr int kPixels = 3000, kSpp = 16;
  double s = 0, q = 0;
  for (int p = 0; p < kPixels; ++p) {
    Rng rng(seed, static_cast<uint64_t>(p));
    PixelSequence seq;
    seq.key = (static_cast<uint64_t>(rng.next_u32()) << 32) | rng.next_u32();
    double sum = 0;
    for (int i = 0; i < kSpp; ++i) {
      seq.index = static_cast<uint64_t>(i);
      sum += luminance(gather_reflected_radiance(tracer, nullptr, x, wo, 4, rng, nullptr, strata ? &seq : nullptr));
    }
    const double v = sum / kSpp;
    s += v;
    q += v * v;
  }
  PixelMoments m;
  m.mean = s / kPixels;
  m.var = std::max(0.0, q / kPixels - m.mean * m.mean) * kPixels / (kPixels - 1);
  return m;
}

TEST(PixelStrata, PenumbraPixelKeepsItsMeanWithLessVariance) {
  const World world(penumbra_scene());
  const PathTracer tracer(world, PathTracerOptions{});
  const auto at = test::find_patch(world, Vec3{0.0f, 0.0f, 0.0f});
  ASSERT_LT(at.patch, world.patch_count());
  const SurfacePoint x = make_surface_point(world, static_cast<uint32_t>(at.patch), at.b1, at.b2, true);
  const Vec3 wo = normalize(Vec3{0.3f, 0.2f, 1.0f});
  const PixelMoments plain = pixel_moments(tracer, x, wo, false, 21);
  const PixelMoments strata = pixel_moments(tracer, x, wo, true, 22);
  std::printf("penumbra pixel of 16 spp: independent %.5f (var %.3g), stratified %.5f (var %.3g): %.1fx less\n",
              plain.mean, plain.var, strata.mean, strata.var, plain.var / strata.var);
  ASSERT_GT(plain.mean, 0.0);
  // Unbiased: the two means agree within their standard errors.
  const double sigma = std::sqrt(plain.var / 3000 + strata.var / 3000);
  EXPECT_LT(std::abs(strata.mean - plain.mean), 4 * sigma);
  // Stratified across the 16 samples: a clearly smaller variance of the pixel's mean (measured
  // 1.6x less; independent numbers, or a sequence index that did not advance, give a ratio of ~1,
  // the variances' standard errors ~3% here).
  EXPECT_LT(strata.var, 0.8 * plain.var);
}

TEST(PixelStrata, GlossyPenumbraPixelKeepsItsMean) {
  const World world(penumbra_scene(/*glossy_floor=*/true));
  const PathTracer tracer(world, PathTracerOptions{});
  const auto at = test::find_patch(world, Vec3{0.0f, 0.0f, 0.0f});
  ASSERT_LT(at.patch, world.patch_count());
  const SurfacePoint x = make_surface_point(world, static_cast<uint32_t>(at.patch), at.b1, at.b2, true);
  // Toward the mirror direction of the light's centre: the highlight, where both lobes weigh.
  const Vec3 wo = normalize(Vec3{0.1f, 0.0f, 1.0f});
  const PixelMoments plain = pixel_moments(tracer, x, wo, false, 23);
  const PixelMoments strata = pixel_moments(tracer, x, wo, true, 24);
  std::printf("glossy penumbra pixel of 16 spp: independent %.5f (var %.3g), stratified %.5f (var %.3g)\n", plain.mean,
              plain.var, strata.mean, strata.var);
  ASSERT_GT(plain.mean, 0.0);
  EXPECT_LT(std::abs(strata.mean - plain.mean), 4 * std::sqrt(plain.var / 3000 + strata.var / 3000));
}

}  // namespace
}  // namespace metrolux
