// The final-gather image pass (render/image_pass.h, render/gather.h) against the path tracer on
// McGuire's mirror, sphere and glossy boxes and a glossy built-in, with the same materials:
// the image mean within 2% and every 8x8 block within its measured noise; and the smooth mode
// (--no-gather), which shades mirrors and sharp lobes through the patch representative, fails
// the same block test on the mirror boxes (so the test can fail).
//
// TOLERANCE of a block: 4 sigma of the difference, sigma^2 = the path tracer's variance of the
// block mean (its per-pixel variance_of_mean, pixels independent) + the variance of the mean of
// the kSeeds gather images (the larger of their spread over the seeds / kSeeds, which includes
// the solver's noise, and their own film variance / kSeeds), plus a DISCRETISATION ALLOWANCE of
// 3% of the block: the gather reads the patch solution (interpolated per vertex) one bounce away,
// so the solution's piecewise-constant error enters only blurred, and short gather rays (corners,
// contacts) trace on instead of reading it.
#include "metrolux/render/image_pass.h"

#include "image_pass_test_util.h"
#include "support/test_paths.h"

#include "metrolux/scene/load.h"

#include <gtest/gtest.h>

#include <cmath>

namespace metrolux {
namespace {

using test::block_mean;
using test::block_variance_of_mean;
using test::mean_var;

constexpr int kBlock = 8;
constexpr int kSeeds = 3;
constexpr int kSize = 32;

struct GatherComparison {
  int blocks = 0, failed = 0, failed_smooth = 0;
  double mean_pt = 0, mean_gather = 0, mean_smooth = 0;
  double median_rel_sigma = 0;
};

GatherComparison compare_gather(const World& world, long long rays, int gather_spp, int pt_spp) {
  const Camera cam = world.scene().has_camera ? test::with_size(world.scene().camera, kSize, kSize)
                                              : frame_camera(bounds_of(world.mesh()), kSize, kSize);
  const FilmResult ref = test::path_reference(world, cam, pt_spp, 77);

  SolverOptions so;
  so.rays = rays;
  ImagePassOptions po;
  po.spp = gather_spp;
  po.compute_variance = true;
  ImagePassOptions smooth;
  smooth.gather = false;
  smooth.spp = 16;
  std::vector<Image> gathers, film_vars, smooths;
  for (int k = 0; k < kSeeds; ++k) {
    so.seed = po.seed = smooth.seed = 500 + k;
    ImagePass pass(world, cam, po), smooth_pass(world, cam, smooth);
    SolverCallbacks cb;
    cb.on_iteration = smooth_pass.iteration_callback();
    const RadianceState state = solve(world, so, nullptr, cb);
    ImagePassStats st;
    gathers.push_back(pass.compose(state, &st));
    film_vars.push_back(st.variance_of_mean);
    smooths.push_back(smooth_pass.compose(state));
    for (const Rgb& p : gathers.back().pixels) {
      EXPECT_TRUE(is_finite(p));
      EXPECT_GE(std::min({p.r, p.g, p.b}), 0.0f);
    }
  }

  GatherComparison c;
  c.mean_pt = test::image_mean(ref.image);
  for (int k = 0; k < kSeeds; ++k) {
    c.mean_gather += test::image_mean(gathers[k]) / kSeeds;
    c.mean_smooth += test::image_mean(smooths[k]) / kSeeds;
  }
  std::vector<double> rel_sigmas;
  for (int by = 0; by < kSize / kBlock; ++by)
    for (int bx = 0; bx < kSize / kBlock; ++bx) {
      std::vector<double> g, s;
      double film_var = 0;
      for (int k = 0; k < kSeeds; ++k) {
        g.push_back(block_mean(gathers[k], bx, by, kBlock));
        s.push_back(block_mean(smooths[k], bx, by, kBlock));
        film_var += block_variance_of_mean(film_vars[k], bx, by, kBlock) / kSeeds;
      }
      const auto [m, spread] = mean_var(g);
      const auto [ms, spread_s] = mean_var(s);
      const double pt = block_mean(ref.image, bx, by, kBlock);
      const double var_pt = block_variance_of_mean(ref.variance_of_mean, bx, by, kBlock);
      const double sigma = std::sqrt(var_pt + std::max(spread, film_var) / kSeeds);
      const double tol = 4 * sigma + 0.03 * pt;
      ++c.blocks;
      if (pt > 0) rel_sigmas.push_back(sigma / pt);
      if (std::abs(m - pt) > tol) {
        ++c.failed;
        ADD_FAILURE() << world.scene().name << " block (" << bx << "," << by << "): gather " << m << " path tracer "
                      << pt << " sigma " << sigma;
      }
      const double sigma_s = std::sqrt(var_pt + spread_s / kSeeds);
      if (std::abs(ms - pt) > 4 * sigma_s + 0.03 * pt) ++c.failed_smooth;
    }
  std::sort(rel_sigmas.begin(), rel_sigmas.end());
  c.median_rel_sigma = rel_sigmas.empty() ? 0.0 : rel_sigmas[rel_sigmas.size() / 2];
  std::printf(
      "%s: %d blocks, %d failed (smooth mode: %d); median sigma %.4f of the block; mean PT %.5f gather "
      "%.5f (%+.2f%%) smooth %.5f (%+.2f%%)\n",
      world.scene().name.c_str(), c.blocks, c.failed, c.failed_smooth, c.median_rel_sigma, c.mean_pt, c.mean_gather,
      100 * (c.mean_gather / c.mean_pt - 1), c.mean_smooth, 100 * (c.mean_smooth / c.mean_pt - 1));
  return c;
}

World mcguire(const std::string& name, long long patches) {
  WorldOptions wo;
  wo.tessellation.target_patches = patches;
  return World(load_scene(test::scene_path("cornell_box_mcguire/" + name + ".obj")), wo);
}

void expect_agreement(const GatherComparison& c, double mean_tolerance = 0.02) {
  EXPECT_EQ(c.failed, 0);
  EXPECT_NEAR(c.mean_gather, c.mean_pt, mean_tolerance * c.mean_pt);
  EXPECT_LT(c.median_rel_sigma, 0.03) << "the comparison must be able to see a few % of error";
}

TEST(ImagePassGather, MirrorBoxMatchesPathTracer) {
  const GatherComparison c = compare_gather(mcguire("CornellBox-Mirror", 0), 300'000, 256, 1024);
  expect_agreement(c);
  EXPECT_GT(c.failed_smooth, 0) << "the smooth mode shades the mirror by its representative";
}

TEST(ImagePassGather, SphereBoxMatchesPathTracer) {
  const GatherComparison c = compare_gather(mcguire("CornellBox-Sphere", 0), 300'000, 256, 1024);
  // The right sphere is glass (illum 7, docs/DESIGN.md §2.4): the light it transmits is not in
  // the patch solution, so the gather finds the sphere's caustics only along its own paths and
  // the walls' second bounce of them is missing: measured -2.3% in the mean (0 blocks failed).
  expect_agreement(c, 0.03);
  EXPECT_GT(c.failed_smooth, 0) << "the smooth mode shades the spheres by their representatives";
}

TEST(ImagePassGather, GlossyBoxMatchesPathTracer) {
  expect_agreement(compare_gather(mcguire("CornellBox-Glossy", 0), 300'000, 256, 1024));
}

TEST(ImagePassGather, GlossyBuiltinMatchesPathTracer) {
  WorldOptions wo;
  wo.tessellation.target_patches = 1500;
  expect_agreement(compare_gather(World(test::cornell_glossy(), wo), 300'000, 256, 1024));
}

}  // namespace
}  // namespace metrolux
