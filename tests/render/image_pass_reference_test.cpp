// The smooth image pass (--no-gather) against the path-traced reference (docs/DESIGN.md §11.3
// "Image"; the final gather has its own, image_pass_gather_test.cpp): the Cornell box and a
// Cornell box with glossy floor and back wall, compared in 8x8-pixel block means; and the
// same comparison with Ld (total) in place of Ld_ind must fail (direct light counted twice).
//
// TOLERANCE of a block: 4 sigma of the difference of the two estimates, sigma^2 = the path
// tracer's variance of the block mean (from its per-pixel variance_of_mean, pixels independent)
// + the image pass's variance of its 3-seed mean (spread of the block over the seeds / 3),
// plus a DISCRETISATION ALLOWANCE of 5% of the block's indirect part (diffuse + glossy). The
// patch solution is piecewise constant (Ld_ind per patch, interpolated per vertex), so it
// misses the variation of indirect light inside a patch and smears it across corners; at the
// tessellation used (~1500 patches, patch edge ~2% of the box) that is a few % of the
// indirect light near the box's edges and less elsewhere. Counting direct light twice adds
// the whole direct part (~50-80% of a block), far beyond this allowance.
//
// The glossy box needs 1.2M solver rays: at 600k one block (bottom left: the glossy floor at
// grazing view next to the red wall) came out 8% high against a 3-seed sigma of 1%; at 1.2M,
// 2.4M and 9.6M rays (and 6000 patches) every block passes with no excess over 4 sigma.
#include "metrolux/render/image_pass.h"

#include "image_pass_test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace metrolux {
namespace {

using test::block_mean;
using test::block_variance_of_mean;
using test::mean_var;

constexpr int kBlock = 8;
constexpr int kSeeds = 3;

struct Comparison {
  int blocks = 0, failed = 0;
  std::vector<int> failed_variant;  // blocks where each variant fails the same test
  double worst_excess = 0;          // max over blocks of (|d| - 4 sigma) / indirect part
  double median_rel_sigma = 0;      // median over blocks of sigma / path-tracer block mean
  double mean_pt = 0, mean_ip = 0, mean_glossy = 0;
  std::vector<double> mean_variant;
};

// Runs the path tracer and kSeeds solves + image passes (options po), plus the variants of po
// on the same solves, and compares block means.
Comparison compare_with_path_tracer(const World& world, const Camera& cam, long long rays, int pt_spp,
                                    const std::vector<ImagePassOptions>& variants) {
  const FilmResult ref = test::path_reference(world, cam, pt_spp, 77);

  SolverOptions so;
  so.rays = rays;
  ImagePassOptions po;
  po.gather = false;
  po.spp = 16;  // glossy_spp: the default snapshots
  std::vector<test::PassRun> runs;
  std::vector<std::vector<Image>> var_images(variants.size());
  for (int k = 0; k < kSeeds; ++k) {
    so.seed = po.seed = 300 + k;
    ImagePass pass(world, cam, po);
    std::vector<std::unique_ptr<ImagePass>> others;
    for (ImagePassOptions v : variants) {
      v.seed = po.seed;
      others.push_back(std::make_unique<ImagePass>(world, cam, v));
    }
    SolverCallbacks cb;
    cb.on_iteration = [&](const RadianceState& st, const IterationStats& is) {
      pass.on_iteration(st, is);
      for (auto& o : others) o->on_iteration(st, is);
    };
    const RadianceState state = solve(world, so, nullptr, cb);
    test::PassRun r;
    r.image = pass.compose(state, &r.stats);
    r.diffuse = pass.diffuse_indirect_image(state);
    r.glossy = pass.glossy_image(state);
    runs.push_back(std::move(r));
    for (size_t j = 0; j < others.size(); ++j) var_images[j].push_back(others[j]->compose(state));
  }

  Comparison c;
  c.failed_variant.assign(variants.size(), 0);
  c.mean_variant.assign(variants.size(), 0.0);
  c.mean_pt = test::image_mean(ref.image);
  for (int k = 0; k < kSeeds; ++k) {
    c.mean_ip += test::image_mean(runs[k].image) / kSeeds;
    c.mean_glossy += test::image_mean(runs[k].glossy) / kSeeds;
    for (size_t j = 0; j < variants.size(); ++j) c.mean_variant[j] += test::image_mean(var_images[j][k]) / kSeeds;
  }
  std::vector<double> rel_sigmas;
  for (int by = 0; by < cam.height / kBlock; ++by)
    for (int bx = 0; bx < cam.width / kBlock; ++bx) {
      std::vector<double> v;
      double indirect = 0;
      for (int k = 0; k < kSeeds; ++k) {
        v.push_back(block_mean(runs[k].image, bx, by, kBlock));
        indirect += (block_mean(runs[k].diffuse, bx, by, kBlock) + block_mean(runs[k].glossy, bx, by, kBlock)) / kSeeds;
      }
      const auto [m, var] = mean_var(v);
      const double pt = block_mean(ref.image, bx, by, kBlock);
      const double var_pt = block_variance_of_mean(ref.variance_of_mean, bx, by, kBlock);
      const double sigma = std::sqrt(var_pt + var / kSeeds);
      const double tol = 4 * sigma + 0.05 * indirect;
      ++c.blocks;
      if (pt > 0) rel_sigmas.push_back(sigma / pt);
      if (std::abs(m - pt) > tol) {
        ++c.failed;
        ADD_FAILURE() << "block (" << bx << "," << by << "): image pass " << m << " path tracer " << pt << " sigma "
                      << sigma << " indirect " << indirect;
      }
      if (indirect > 0) c.worst_excess = std::max(c.worst_excess, (std::abs(m - pt) - 4 * sigma) / indirect);
      for (size_t j = 0; j < variants.size(); ++j) {
        std::vector<double> vw;
        for (int k = 0; k < kSeeds; ++k) vw.push_back(block_mean(var_images[j][k], bx, by, kBlock));
        const auto [mw, varw] = mean_var(vw);
        const double sigma_w = std::sqrt(var_pt + varw / kSeeds);
        if (std::abs(mw - pt) > 4 * sigma_w + 0.05 * indirect) ++c.failed_variant[j];
      }
    }
  std::sort(rel_sigmas.begin(), rel_sigmas.end());
  c.median_rel_sigma = rel_sigmas.empty() ? 0.0 : rel_sigmas[rel_sigmas.size() / 2];
  std::printf(
      "%s: %d blocks, %d failed; median sigma %.4f of the block; mean PT %.4f IP %.4f (glossy part %.4f); "
      "worst excess over 4 sigma %.4f of indirect\n",
      world.scene().name.c_str(), c.blocks, c.failed, c.median_rel_sigma, c.mean_pt, c.mean_ip, c.mean_glossy,
      c.worst_excess);
  for (size_t j = 0; j < variants.size(); ++j)
    std::printf("  variant %zu: %d blocks failed, mean %.4f\n", j, c.failed_variant[j], c.mean_variant[j]);
  return c;
}

ImagePassOptions total_ld_variant() {
  ImagePassOptions o;
  o.gather = false;
  o.spp = 16;
  o.glossy_spp = 4;
  o.diffuse_from_total_Ld = true;
  return o;
}

TEST(ImagePassReference, CornellBoxMatchesPathTracerInBlockMeans) {
  WorldOptions wo;
  wo.tessellation.target_patches = 1500;
  World world(make_builtin_scene("cornell"), wo);
  const Camera cam = test::with_size(world.scene().camera, 32, 32);
  const Comparison c = compare_with_path_tracer(world, cam, 600'000, 256, {total_ld_variant()});
  EXPECT_EQ(c.failed, 0);
  EXPECT_LT(c.median_rel_sigma, 0.02) << "the comparison must be able to see a few % of error";
  // The wrong image (Ld for Ld_ind: direct light twice) must fail the same test in most blocks.
  EXPECT_GT(c.failed_variant[0], c.blocks * 3 / 4);
}

TEST(ImagePassReference, GlossyCornellBoxMatchesPathTracerInBlockMeans) {
  WorldOptions wo;
  wo.tessellation.target_patches = 1500;
  World world(test::cornell_glossy(), wo);
  const Camera cam = test::with_size(world.scene().camera, 32, 32);
  ImagePassOptions no_glossy = total_ld_variant();
  no_glossy.diffuse_from_total_Ld = false;
  no_glossy.glossy_spp = 0;
  const Comparison c = compare_with_path_tracer(world, cam, 1'200'000, 256, {total_ld_variant(), no_glossy});
  EXPECT_EQ(c.failed, 0);
  EXPECT_LT(c.median_rel_sigma, 0.02);
  EXPECT_GT(c.failed_variant[0], c.blocks * 3 / 4);
  // Without the glossy indirect term the image is too dark where the glossy surfaces are.
  EXPECT_GT(c.failed_variant[1], 0);
}

}  // namespace
}  // namespace metrolux

namespace metrolux {
namespace {

// The paper's `room` (closed, a light the camera does not see, a glossy floor, the statue of
// 20480 small patches) through the same comparison. Its statue is noisy at 1M rays, so the
// blocks' sigma is larger here and the test does not claim to tell the wrong variant apart;
// it checks that the full image agrees with the path tracer within that measured noise.
TEST(ImagePassReference, RoomMatchesPathTracerInBlockMeans) {
  World world(make_builtin_scene("room"));
  const Camera cam = test::with_size(world.scene().camera, 32, 24);
  const Comparison c = compare_with_path_tracer(world, cam, 1'000'000, 256, {});
  EXPECT_EQ(c.failed, 0);
  EXPECT_LT(c.median_rel_sigma, 0.1) << "the comparison must still resolve errors of ~10%";
}

}  // namespace
}  // namespace metrolux
