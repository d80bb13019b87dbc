// Sky portals (docs/DESIGN.md §2.9): the window room (scene/builtin_scenes.h), a closed room lit
// only through a window, with a portal over the window and without one.
//   - The solver's light inside the room (the reflected power of every inside side, plain
//     shooting over seeds) is the same with the portal as without, under a uniform sky, under a
//     sky and a sun (the environment branch and its mirror), and with a fallback share of
//     ordinary sky rays (the mixture of both), each within 4 standard errors from the seeds;
//     and it is less noisy with the portal.
//   - The default image (solver + final gather) with the portal against the path tracer.
#include "metrolux/scene/builtin_scenes.h"
#include "metrolux/solver/solver.h"
#include "metrolux/world/world.h"

#include "image_pass_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace metrolux::test {
namespace {

// Sum over the sides that face into the room [0,4] x [0,2.8] x [0,5] of A Lum(Ld).
double interior_power(const World& w, const RadianceState& st) {
  double sum = 0;
  for (size_t p = 0; p < w.patch_count(); ++p) {
    if (w.is_sky(p)) continue;
    const Vec3 c = w.patch(p).point(1.0f / 3, 1.0f / 3);
    for (bool front : {true, false}) {
      const size_t s = side_index(p, front);
      const Vec3 q = c + st.side_normal(s) * 0.01f;
      if (!(q.x > 0 && q.x < 4 && q.y > 0 && q.y < 2.8f && q.z > 0 && q.z < 5)) continue;
      sum += w.patch_area(p) * luminance(st.side(s).Ld);
    }
  }
  return sum;
}

struct Estimate {
  double mean = 0, se = 0, rel_sd = 0;  // over the seeds: mean, its standard error, sd / mean
};

// Plain shooting (independent rays: the seeds are independent estimates) of interior_power.
Estimate interior_estimate(const Scene& scene, size_t rays, int seeds) {
  WorldOptions wo;
  wo.tessellation.target_patches = 600;
  const World w(scene, wo);
  std::vector<double> v;
  for (int k = 0; k < seeds; ++k) {
    SolverOptions so;
    so.method = SolverMethod::shooting;
    so.rays = rays;
    so.threads = 2;
    so.seed = 100 + static_cast<uint64_t>(k);
    v.push_back(interior_power(w, solve(w, so)));
  }
  Estimate e;
  for (double x : v) e.mean += x;
  e.mean /= static_cast<double>(v.size());
  double var = 0;
  for (double x : v) var += (x - e.mean) * (x - e.mean);
  var /= static_cast<double>(v.size() - 1);
  e.se = std::sqrt(var / static_cast<double>(v.size()));
  e.rel_sd = std::sqrt(var) / e.mean;
  return e;
}

Scene room(bool portal, bool sun, float fallback = 0) {
  builtin::WindowRoomOptions o;
  o.portal = portal;
  Scene s = builtin::window_room(o);
  if (sun) s.sun = Sun{normalize(Vec3{0.15f, 0.5f, -1.0f}), Rgb{20.0f}, 0.53f};
  s.portal_fallback = fallback;
  return s;
}

void expect_same(const char* what, const Estimate& without, const Estimate& with) {
  std::printf("%s: without portal %.5g +- %.2g (sd %.3f), with %.5g +- %.2g (sd %.3f): ratio %.4f\n", what,
              without.mean, without.se, without.rel_sd, with.mean, with.se, with.rel_sd, with.mean / without.mean);
  EXPECT_LT(std::abs(with.mean - without.mean), 4 * std::hypot(with.se, without.se)) << what;
}

TEST(SkyPortal, TheRoomReceivesTheSameLightThroughThePortalUnderASky) {
  const Estimate without = interior_estimate(room(false, false), 400'000, 6);
  const Estimate with = interior_estimate(room(true, false), 100'000, 6);
  expect_same("sky", without, with);
  // A quarter of the rays, and still less noise: the sky's rays start where they enter.
  EXPECT_LT(with.rel_sd, without.rel_sd);
}

TEST(SkyPortal, TheRoomReceivesTheSameLightThroughThePortalUnderASkyAndASun) {
  const Estimate without = interior_estimate(room(false, true), 400'000, 6);
  const Estimate with = interior_estimate(room(true, true), 100'000, 6);
  expect_same("sky+sun", without, with);
  EXPECT_LT(with.rel_sd, without.rel_sd);
  // With a third of the sky's rays shot from the whole enclosure (both kinds in one estimator).
  const Estimate mixed = interior_estimate(room(true, true, 0.3f), 200'000, 6);
  expect_same("sky+sun, fallback 0.3", without, mixed);
}

// The default image (metropolis, final gather) of the room with its portal under a sky and a
// sun against the path tracer (which does not use portals): mean within 3% + 4 sigma, 12 x 12
// blocks within 8% + 4 sigma.
TEST(SkyPortal, DefaultImageAgreesWithThePathTracer) {
  const Scene scene = room(true, true);
  WorldOptions wo;
  wo.tessellation.target_patches = 4000;
  const World w(scene, wo);
  const Camera cam = with_size(scene.camera, 48, 36);
  const FilmResult ref = path_reference(w, cam, 128, 11);
  SolverOptions so;
  so.rays = 500'000;
  so.threads = 2;
  ImagePassOptions po;
  po.spp = 8;
  const PassRun run = solve_and_compose(w, cam, so, po, 3);
  const BlockComparison c = compare_blocks(run.image, ref, 12, 0.08);
  std::printf("portal: default/path %.4f (path sigma %.4f), %d of %d blocks off\n", c.image_mean / c.path_mean,
              c.path_sigma / c.path_mean, c.failed, c.blocks);
  EXPECT_EQ(c.failed, 0);
  EXPECT_LT(std::abs(c.image_mean - c.path_mean), 0.03 * c.path_mean + 4 * c.path_sigma);
}

}  // namespace
}  // namespace metrolux::test
