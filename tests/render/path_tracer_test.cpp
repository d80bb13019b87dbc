// Path tracer: furnace (analytic 2 everywhere), determinism, and the per-patch estimator against
// the deterministic radiosity reference on a closed diffuse box.
#include "metrolux/render/path_tracer.h"

#include "metrolux/scene/builtin.h"
#include "metrolux/solver/reference_radiosity.h"
#include "render_test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace metrolux {
namespace {

// A camera inside the scene's bounds looking along -z with a wide field of view.
Camera inside_camera(const World& world, int w, int h) {
  const Bounds b = bounds_of(world.mesh());
  Camera c;
  c.eye = b.center() + Vec3{0.05f, 0.03f, 0.02f} * b.diagonal();
  c.target = c.eye + Vec3{0.2f, -0.1f, -1.0f};
  c.fov_y_deg = 100;
  c.width = w;
  c.height = h;
  return c;
}

// Furnace: closed cube, Le = 1 and kd = 0.5 everywhere, so L = 1 / (1 - 0.5) = 2 for every
// pixel (docs/DESIGN.md §11.2). The image mean must be 2 within its standard error (z-test), and only
// a small fraction of pixels may sit more than 4 sigma from 2. Sigma is the pooled standard error
// of a pixel (mean over pixels of the per-pixel variance of the mean): the per-pixel estimate
// itself is unreliable at low spp for this right-skewed estimator (a pixel that drew no large
// sample has both a low mean and a small sample variance). Measured at 16 spp: with the pooled
// sigma the Gaussian-like tail is ~0.1%; a leak or a wrong weight moves most pixels.
TEST(PathTracer, FurnaceIsTwoEverywhere) {
  World world(make_builtin_scene("furnace"));
  PathTracerOptions o;
  o.film.spp = 16;
  o.film.seed = 9;
  o.film.compute_variance = true;
  PathTracer pt(world, o);
  const FilmResult r = pt.render(inside_camera(world, 48, 48));
  const int n = static_cast<int>(r.image.pixels.size());
  double sum = 0, var_sum = 0;
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(r.image.pixels[i][c], r.image.pixels[i].g);  // grey
    sum += r.image.pixels[i].g;
    var_sum += r.variance_of_mean.pixels[i].g;
  }
  const double mean = sum / n, se = std::sqrt(var_sum) / n;  // pixels are independent
  const double sigma_pixel = std::sqrt(var_sum / n);
  // Power: the noise must be small enough that a 1% bias (0.02) would show at > 4 sigma.
  EXPECT_LT(se, 0.005);
  EXPECT_NEAR(mean, 2.0, 4 * se);
  int outliers = 0;
  for (int i = 0; i < n; ++i) outliers += std::abs(r.image.pixels[i].g - 2.0) > 4 * sigma_pixel ? 1 : 0;
  EXPECT_LT(outliers, n / 200) << "pixels beyond 4 sigma of " << sigma_pixel;
}

TEST(PathTracer, SameSeedSameImageForAnyThreadCount) {
  World world(make_builtin_scene("cornell"));
  PathTracerOptions o;
  o.film.spp = 2;
  o.film.seed = 5;
  Camera cam = world.scene().has_camera ? world.scene().camera : frame_camera(bounds_of(world.mesh()), 24, 20);
  cam.width = 24;
  cam.height = 20;
  o.film.threads = 1;
  const FilmResult a = PathTracer(world, o).render(cam);
  o.film.threads = 2;
  const FilmResult b = PathTracer(world, o).render(cam);
  o.film.threads = 0;
  const FilmResult c = PathTracer(world, o).render(cam);
  EXPECT_TRUE(a.image.pixels == b.image.pixels);
  EXPECT_TRUE(a.image.pixels == c.image.pixels);
  o.film.seed = 6;
  const FilmResult d = PathTracer(world, o).render(cam);
  EXPECT_FALSE(a.image.pixels == d.image.pixels);
  double total = 0;
  for (const Rgb& p : a.image.pixels) total += luminance(p);
  EXPECT_GT(total, 0.0);  // the cornell box is lit
}

TEST(PathTracer, MaxDepthZeroIsEmissionOnlyAndOneIsDirectOnly) {
  // Floor under a light: with max_depth 1 the floor's radiance is the direct part only, which
  // here is all there is (the light is black, no second bounce). max_depth 0: emission only.
  World world(test::floor_under_square_light(test::diffuse(Rgb{0.5f}), Rgb{2.0f}, 1.0f, 1.0f));
  const auto at = test::find_patch(world, {0, 0, 0});
  const SurfacePoint x = make_surface_point(world, static_cast<uint32_t>(at.patch), at.b1, at.b2, true);
  const double F = 4 * test::point_to_corner_rectangle_form_factor(0.5, 0.5, 1.0);
  for (int depth : {0, 1, 5}) {
    PathTracerOptions o;
    o.max_depth = depth;
    PathTracer pt(world, o);
    Rng rng(1);
    double s = 0, q = 0;
    const int n = 50000;
    for (int i = 0; i < n; ++i) {
      const double L = pt.outgoing_radiance(x, Vec3{0, 0, 1}, rng).g;
      s += L;
      q += L * L;
    }
    const double mean = s / n, se = std::sqrt(std::max(0.0, q / n - mean * mean) / n);
    const double exact = depth == 0 ? 0.0 : 0.5 * 2.0 * F;
    EXPECT_NEAR(mean, exact, 5 * se + 1e-9) << "depth " << depth;
  }
}

// Patch estimator against the patch-radiosity reference on a closed diffuse box with a ceiling
// light (tessellated to 400 patches).
//
// Tolerance = 4 sigma of the combined Monte Carlo error (the path tracer's standard error and
// the reference's reflected_std_error, which for a small light is dominated by the noise of the
// form factor to the light) + a discretisation allowance of 4% of the value. The reference is
// the piecewise-constant solution: it assumes each patch radiates its average radiance
// uniformly, while the path tracer measures the true area average. Measured on this box with
// 65536 rays per side and 20000 path samples per patch (/tmp/cmp-style run, see the report):
// chi^2/n = 2.15 over 134 patches, and the residual beyond 4 sigma is at most 2.8% (raw
// differences up to 5.7%), all on ceiling patches next to a wall: the ceiling is lit only by
// the walls, whose radiance varies strongly right under the ceiling (they see the light at
// grazing angles there), which is exactly where constant patches are worst. At 120 patches the
// same corner patches are off by up to 7.7%. A missing bounce or a double-counted emitter hit
// shifts most patches by 10% or more, far outside 4%.
TEST(PathTracer, PatchEstimatorMatchesRadiosityReference) {
  WorldOptions wo;
  wo.tessellation.target_patches = 400;
  World world(test::closed_box_with_light(3, Rgb{6.0f, 5.0f, 4.0f}), wo);
  RadiosityOptions ro;
  ro.rays_per_side = 8192;
  ro.seed = 3;
  const RadiosityReference ref = solve_reference_radiosity(world, ro);

  PathTracerOptions po;
  PathTracer pt(world, po);
  Rng rng(17);
  const int samples = 3000;
  int checked = 0;
  double worst_excess = 0;
  for (size_t p = 0; p < world.patch_count(); p += 9) {  // a spread of patches, front (inside)
    const size_t s = side_index(p, true);
    const PatchEstimate e = estimate_patch_radiance(pt, p, true, samples, rng);
    for (int c = 0; c < 3; ++c) {
      const double expected = ref.radiance[s][c];
      const double se = std::hypot(e.std_error[c], ref.reflected_std_error[s][c]);
      const double tol = 4 * se + 0.04 * expected;
      EXPECT_NEAR(e.mean[c], expected, tol) << "patch " << p << " channel " << c;
      worst_excess = std::max(worst_excess, (std::abs(e.mean[c] - expected) - 4 * se) / expected);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
  RecordProperty("worst_excess_over_4sigma", std::to_string(worst_excess));
}

}  // namespace
}  // namespace metrolux
