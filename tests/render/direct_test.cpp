// Direct illumination: the emitter-only, BRDF-only and MIS estimators must agree in expectation
// with each other and with the exact value (analytic point-to-rectangle form factor for a
// diffuse floor; fine deterministic quadrature over the light for a glossy one).
#include "metrolux/render/direct.h"

#include "render_test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace metrolux {
namespace {

struct Stats {
  double mean[3] = {0, 0, 0}, se[3] = {0, 0, 0};
};

Stats run(const World& world, const EmitterSampler& emitters, const SurfacePoint& x, Vec3 wo, DirectStrategy strategy,
          int n, uint64_t seed) {
  Rng rng(seed, 7);
  double s[3] = {0, 0, 0}, q[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const Rgb L = estimate_direct(world, emitters, x, wo, rng, 1, strategy);
    for (int c = 0; c < 3; ++c) {
      s[c] += L[c];
      q[c] += double(L[c]) * L[c];
    }
  }
  Stats st;
  for (int c = 0; c < 3; ++c) {
    st.mean[c] = s[c] / n;
    st.se[c] = std::sqrt(std::max(0.0, q[c] / n - st.mean[c] * st.mean[c]) / (n - 1));
  }
  return st;
}

// Midpoint quadrature over the light square of f(wi, wo) Le cos_x cos_y / r^2 dA: smooth
// integrand, an m x m grid is accurate far beyond the Monte Carlo error here.
Rgb quadrature(const World& world, const SurfacePoint& x, Vec3 wo, Rgb Le, float side, float height, int m) {
  Rgbd sum;
  const double cell = double(side) / m;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const Vec3 y{static_cast<float>(-side / 2 + (i + 0.5) * cell), static_cast<float>(-side / 2 + (j + 0.5) * cell),
                   height};
      const Vec3 d = y - x.position;
      const float r2 = dot(d, d);
      const Vec3 wi = d / std::sqrt(r2);
      float cos_x = 0;
      const Rgb f = eval_brdf(world, x, wi, wo, &cos_x);
      const float cos_y = wi.z;  // light normal is -z, wi points up
      sum += f * Le * static_cast<float>(cos_x * cos_y / r2 * cell * cell);
    }
  return sum.to_rgb();
}

class DirectLightTest : public ::testing::Test {
 protected:
  static constexpr float kSide = 1.0f, kHeight = 0.8f;
  const Rgb kLe{4.0f, 2.0f, 1.0f};

  void check(const Material& floor, Vec3 wo, const Rgb& exact, int n) {
    World world(test::floor_under_square_light(floor, kLe, kSide, kHeight));
    EmitterSampler emitters(world);
    ASSERT_EQ(emitters.side_count(), 2u);
    const auto at = test::find_patch(world, {0, 0, 0});
    ASSERT_LT(at.patch, world.patch_count());
    const SurfacePoint x = make_surface_point(world, static_cast<uint32_t>(at.patch), at.b1, at.b2, true);
    const Stats st[3] = {run(world, emitters, x, wo, DirectStrategy::mis, n, 1),
                         run(world, emitters, x, wo, DirectStrategy::emitter_only, n, 2),
                         run(world, emitters, x, wo, DirectStrategy::brdf_only, n, 3)};
    const char* names[3] = {"mis", "emitter_only", "brdf_only"};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) {
        SCOPED_TRACE(testing::Message() << names[k] << " channel " << c);
        // Power: the standard error must be small against the value, else the test is toothless.
        EXPECT_LT(st[k].se[c], 0.01 * exact[c]);
        // Fixed seeds; 5 sigma over 9 comparisons (false-alarm rate ~5e-6 for a correct code).
        EXPECT_NEAR(st[k].mean[c], exact[c], 5 * st[k].se[c] + 1e-4 * exact[c]);
      }
  }
};

TEST_F(DirectLightTest, DiffuseFloorMatchesRectangleFormFactor) {
  const Rgb kd{0.7f, 0.5f, 0.3f};
  // Lo = kd/pi * E, E = pi Le F, F the form factor from the point to the light (4 corner rects).
  const double F = 4 * test::point_to_corner_rectangle_form_factor(kSide / 2, kSide / 2, kHeight);
  const Rgb exact = kd * kLe * static_cast<float>(F);
  // The quadrature the glossy test relies on must reproduce the analytic value.
  {
    World world(test::floor_under_square_light(test::diffuse(kd), kLe, kSide, kHeight));
    const auto at = test::find_patch(world, {0, 0, 0});
    const SurfacePoint x = make_surface_point(world, static_cast<uint32_t>(at.patch), at.b1, at.b2, true);
    const Rgb q = quadrature(world, x, normalize(Vec3{0.3f, 0.1f, 1}), kLe, kSide, kHeight, 400);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(q[c], exact[c], 1e-4 * exact[c]);
  }
  check(test::diffuse(kd), normalize(Vec3{0.3f, 0.1f, 1}), exact, 200000);
}

TEST_F(DirectLightTest, GlossyFloorMatchesQuadrature) {
  Material floor = test::diffuse(Rgb{0.2f});
  floor.ks = Rgb{0.6f, 0.5f, 0.4f};
  floor.exponent = 20;
  // Viewer near the mirror direction of the light, so the lobe dominates.
  const Vec3 wo = normalize(Vec3{0.15f, 0.05f, 1});
  World world(test::floor_under_square_light(floor, kLe, kSide, kHeight));
  const auto at = test::find_patch(world, {0, 0, 0});
  const SurfacePoint x = make_surface_point(world, static_cast<uint32_t>(at.patch), at.b1, at.b2, true);
  const Rgb exact = quadrature(world, x, wo, kLe, kSide, kHeight, 800);
  check(floor, wo, exact, 200000);
}

TEST(DirectLight, BehindTheSurfaceIsBlack) {
  World world(test::floor_under_square_light(test::diffuse(Rgb{0.5f}), Rgb{1.0f}, 1.0f, 1.0f));
  EmitterSampler emitters(world);
  const auto at = test::find_patch(world, {0, 0, 0});
  // Seen from below the floor (back side): the light above cannot reach that side.
  const SurfacePoint x = make_surface_point(world, static_cast<uint32_t>(at.patch), at.b1, at.b2, false);
  Rng rng(3);
  const Rgb L = estimate_direct(world, emitters, x, Vec3{0, 0, -1}, rng, 1000);
  EXPECT_EQ(L, Rgb{0.0f});
  // Viewer direction on the wrong side of the front: also black.
  const SurfacePoint xf = make_surface_point(world, static_cast<uint32_t>(at.patch), at.b1, at.b2, true);
  EXPECT_EQ(estimate_direct(world, emitters, xf, Vec3{0, 0, -1}, rng, 100), Rgb{0.0f});
}

}  // namespace
}  // namespace metrolux
