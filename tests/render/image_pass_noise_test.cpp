// The image pass's noise estimate (the figure --image-noise stops on and the progress bar shows)
// on a real scene: with the gather's pixel-stratified numbers, the noise the film predicts from
// one render matches the noise measured across image seeds on one solution (same metric,
// render/film.h film_noise_across). The earlier estimate (the sample variance, as if the samples
// were independent) predicted 1.31x the measured noise of cornell at 96x96 and 16 spp (1.6x at
// 512x512 and 20 spp; README, `metrolux bench noise`): it would fail here. In much smaller
// images (48x48) the pixels the light's edge crosses weigh more, and there a rare sample on the
// light raises the pixel's own mean, the estimate's denominator, with its difference: the
// estimate then reads 0.7-0.8x the measured noise.
#include "metrolux/render/image_pass.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/solver/solver.h"

#include "image_pass_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

namespace metrolux {
namespace {

TEST(ImagePassNoise, PredictedNoiseMatchesTheSeedToSeedNoise) {
  constexpr int kSize = 96, kSeeds = 8;
  const World world(make_builtin_scene("cornell"));
  const Camera cam = test::with_size(world.scene().camera, kSize, kSize);
  SolverOptions so;
  so.rays = 100'000;
  so.seed = 3;
  const RadianceState state = solve(world, so);
  for (int spp : {8, 16}) {
    std::vector<Image> images;
    double predicted2 = 0;
    for (int k = 0; k < kSeeds; ++k) {
      ImagePassOptions po;
      po.spp = 4;
      po.passes = spp / 4;
      po.seed = 40 + k;
      po.compute_variance = true;  // the film's noise estimate, as with a noise target
      ImagePass pass(world, cam, po);
      ImagePassStats st;
      images.push_back(pass.compose(state, &st));
      ASSERT_GT(st.noise, 0.0);
      predicted2 += st.noise * st.noise / kSeeds;
    }
    std::vector<const Image*> ptrs;
    for (const Image& im : images) ptrs.push_back(&im);
    const double measured = film_noise_across(ptrs), predicted = std::sqrt(predicted2);
    std::printf("cornell %dx%d, %d spp: noise predicted %.4f, measured across %d seeds %.4f (ratio %.3f)\n", kSize,
                kSize, spp, predicted, kSeeds, measured, predicted / measured);
    // 2304 pixels x 8 renders of one degree of freedom each, 7 across seeds: a few percent of
    // sampling error on the ratio, the rest the tails of the gather's samples.
    EXPECT_NEAR(predicted / measured, 1.0, 0.15) << spp << " spp";
  }
}

}  // namespace
}  // namespace metrolux
