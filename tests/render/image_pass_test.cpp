// Image pass (docs/DESIGN.md §8): the furnace through the full pass, no double counting of
// direct light, determinism, and the glossy term.
#include "metrolux/render/image_pass.h"

#include "image_pass_test_util.h"
#include "render_test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace metrolux {
namespace {

using test::mean_var;
using test::solve_and_compose;

// Furnace (closed cube, Le = 1, kd = 0.5 everywhere): every pixel is Le / (1 - rho) = 2:
// Le 1 + direct 0.5 (the whole enclosure is the emitter) + indirect 0.5 (Ld_ind).
//
// Tolerance: the pixel error has two sources, the film/direct noise of the pixel and the
// solver's noise of the patch values it sees. Both are measured by the spread of the pixels
// over 3 independent seeds (pooled over all pixels: ~2000 degrees of freedom). Every pixel of
// every seed must be within 5 pooled sigma of 2 (a few outliers allowed), and the mean over all
// pixels and seeds within 4 of its standard error, computed conservatively as if all pixels of
// a seed were perfectly correlated (sigma_pool / sqrt(seeds)) unless that is weaker than 1%.
// Power: direct counted twice (2.5) or indirect missing (1.5) would be >= 10 sigma away.
TEST(ImagePass, FurnaceIsTwoEverywhere) {
  World world(make_builtin_scene("furnace"));
  const Camera cam = test::with_size(world.scene().camera, 32, 32);
  SolverOptions so;
  so.rays = 300'000;
  ImagePassOptions po;
  po.spp = 16;
  const int seeds = 3;
  std::vector<test::PassRun> runs;
  for (int k = 0; k < seeds; ++k) runs.push_back(solve_and_compose(world, cam, so, po, 11 + k));

  const size_t n = runs[0].image.pixels.size();
  double pooled = 0, all_mean = 0, diffuse_mean = 0, direct_mean = 0;
  for (size_t i = 0; i < n; ++i) {
    std::vector<double> v;
    for (const auto& r : runs) v.push_back(luminance(r.image.pixels[i]));
    pooled += mean_var(v).second;
    for (const auto& r : runs) {
      all_mean += luminance(r.image.pixels[i]);
      diffuse_mean += luminance(r.diffuse.pixels[i]);
      direct_mean += luminance(r.direct.pixels[i]);
    }
  }
  pooled /= static_cast<double>(n);
  const double sigma = std::sqrt(pooled);
  all_mean /= static_cast<double>(n * seeds);
  diffuse_mean /= static_cast<double>(n * seeds);
  direct_mean /= static_cast<double>(n * seeds);
  int outliers = 0;
  for (const auto& r : runs)
    for (const Rgb& p : r.image.pixels)
      for (int c = 0; c < 3; ++c)
        if (std::abs(p[c] - 2.0) > 5 * sigma) ++outliers;
  RecordProperty("pixel_sigma", std::to_string(sigma));
  RecordProperty("mean", std::to_string(all_mean));
  std::printf("furnace: pixel sigma %.4f, mean %.5f (Le+direct %.5f, diffuse indirect %.5f)\n", sigma, all_mean,
              direct_mean, diffuse_mean);
  EXPECT_LT(sigma, 0.05) << "too noisy to tell 2 from 2.5 or 1.5 per pixel";
  EXPECT_LT(outliers, static_cast<int>(3 * n * seeds / 200)) << "pixels beyond 5 sigma of 2";
  const double se_mean = std::max(sigma / std::sqrt(double(seeds)), 0.0);
  EXPECT_NEAR(all_mean, 2.0, std::min(4 * se_mean, 0.02));
  // The split: Le + direct = 1.5 and indirect = 0.5 (no double counting, nothing missing).
  EXPECT_NEAR(direct_mean, 1.5, std::min(4 * se_mean, 0.02));
  EXPECT_NEAR(diffuse_mean, 0.5, std::min(4 * se_mean, 0.02));
}

TEST(ImagePass, SameSeedSameImageForAnyThreadCount) {
  World world(make_builtin_scene("room"));
  const Camera cam = test::with_size(world.scene().camera, 24, 18);
  SolverOptions so;
  so.rays = 60'000;
  so.threads = 1;
  for (const bool gather : {true, false}) {
    ImagePassOptions po;
    po.gather = gather;
    po.spp = 2;
    po.threads = 1;
    so.threads = 1;
    const test::PassRun a = solve_and_compose(world, cam, so, po, 5);
    so.threads = 2;
    po.threads = 2;
    const test::PassRun b = solve_and_compose(world, cam, so, po, 5);
    const test::PassRun c = solve_and_compose(world, cam, so, po, 6);
    if (!gather) {
      EXPECT_GT(a.stats.glossy_samples, 0u) << "the room's floor is glossy";
      EXPECT_NE(test::image_mean(a.glossy), 0.0);
    }
    EXPECT_TRUE(a.image.pixels == b.image.pixels) << "gather " << gather;
    EXPECT_FALSE(a.image.pixels == c.image.pixels) << "gather " << gather;
    EXPECT_GT(test::image_mean(a.image), 0.0);
  }
}

}  // namespace
}  // namespace metrolux
