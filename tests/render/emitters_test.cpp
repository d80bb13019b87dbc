// EmitterSampler: sides chosen in proportion to pi A Lum(Le), points uniform on the triangle,
// pdf_a consistent between sample() and pdf_a(), non-emitting sides 0.
#include "metrolux/render/emitters.h"

#include "metrolux/util/rng.h"
#include "render_test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace metrolux {
namespace {

Scene two_lights_scene() {
  Scene s;
  s.name = "two_lights";
  Material dim = test::diffuse(Rgb{0.0f}, Rgb{1.0f, 0.0f, 0.0f});     // Lum = 0.2126
  Material bright = test::diffuse(Rgb{0.0f}, Rgb{0.0f, 3.0f, 0.0f});  // Lum = 2.1456
  bright.two_sided_emission = true;
  s.materials = {test::diffuse(Rgb{0.5f}), dim, bright};
  test::add_quad(s.mesh, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0);        // not emitting
  test::add_quad(s.mesh, {0, 0, 1}, {2, 0, 1}, {2, 1, 1}, {0, 1, 1}, 1);        // area 2, front only
  test::add_quad(s.mesh, {0, 0, 2}, {1, 0, 2}, {1, 0.5f, 2}, {0, 0.5f, 2}, 2);  // area 0.5, both
  return s;
}

TEST(EmitterSampler, PowerProportionalChoiceAndConsistentPdf) {
  World world(two_lights_scene());
  EmitterSampler emitters(world);
  ASSERT_FALSE(emitters.empty());
  EXPECT_EQ(emitters.side_count(), 2u + 4u);  // dim: 2 triangles x front; bright: 2 x both sides
  const double p_dim = kPi * 2.0 * 0.2126, p_bright = kPi * 0.5 * 2.1456 * 2;  // both sides
  EXPECT_NEAR(emitters.total_power(), p_dim + p_bright, 1e-4 * (p_dim + p_bright));

  // pdf_a integrates to 1 over the emitting sides; 0 where nothing is emitted.
  double integral = 0;
  for (size_t p = 0; p < world.patch_count(); ++p)
    for (bool front : {true, false}) {
      const float pdf = emitters.pdf_a(p, front);
      const Material& m = world.material(p);
      if (!m.emits_from(front)) {
        EXPECT_EQ(pdf, 0.0f);
      }
      integral += pdf * world.patch(p).area;
    }
  EXPECT_NEAR(integral, 1.0, 1e-5);

  // Sampling frequencies: dim light chosen with probability p_dim / total (binomial, 5 sigma).
  Rng rng(11);
  const int n = 200000;
  int dim_count = 0;
  for (int i = 0; i < n; ++i) {
    const EmitterSample s = emitters.sample(rng.uniform_double(), rng.uniform(), rng.uniform());
    EXPECT_FLOAT_EQ(s.pdf_a, emitters.pdf_a(s.patch, s.front));
    const Material& m = world.material(s.patch);
    ASSERT_TRUE(m.emits_from(s.front));
    EXPECT_EQ(s.Le, m.Le);
    const Vec3 expected_normal = s.front ? world.patch(s.patch).normal : -world.patch(s.patch).normal;
    EXPECT_NEAR(dot(s.normal, expected_normal), 1.0f, 1e-6f);
    if (m.Le.r > 0) {
      ++dim_count;
      EXPECT_NEAR(s.point.z, 1.0f, 1e-6f);
      EXPECT_TRUE(s.front);
    }
  }
  const double p = p_dim / (p_dim + p_bright);
  EXPECT_NEAR(dim_count / double(n), p, 5 * std::sqrt(p * (1 - p) / n));
}

TEST(EmitterSampler, UniformPointsOnTheTriangle) {
  Scene s;
  s.materials = {test::diffuse(Rgb{0.0f}, Rgb{1.0f})};
  s.mesh.positions = {{0, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  s.mesh.triangles = {{0, 1, 2}};
  s.mesh.material_ids = {0};
  World world(std::move(s));
  EmitterSampler emitters(world);
  ASSERT_EQ(emitters.side_count(), 1u);
  EXPECT_NEAR(emitters.pdf_a(0, true), 1.0f, 1e-6f);  // area 1
  // Mean of a uniform point is the centroid; x < 1 holds for 3/4 of the area.
  Rng rng(5);
  const int n = 100000;
  double mx = 0, my = 0;
  int left = 0;
  for (int i = 0; i < n; ++i) {
    const EmitterSample e = emitters.sample(rng.uniform_double(), rng.uniform(), rng.uniform());
    mx += e.point.x;
    my += e.point.y;
    left += e.point.x < 1.0f ? 1 : 0;
  }
  // sd of x is 2/sqrt(18) ~ 0.47, of y 0.24.
  EXPECT_NEAR(mx / n, 2.0 / 3, 5 * 0.4714 / std::sqrt(n));
  EXPECT_NEAR(my / n, 1.0 / 3, 5 * 0.2357 / std::sqrt(n));
  EXPECT_NEAR(left / double(n), 0.75, 5 * std::sqrt(0.75 * 0.25 / n));
}

TEST(EmitterSampler, NoEmittersIsEmpty) {
  Scene s;
  s.materials = {test::diffuse(Rgb{0.5f})};
  test::add_quad(s.mesh, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0);
  World world(std::move(s));
  EmitterSampler emitters(world);
  EXPECT_TRUE(emitters.empty());
  EXPECT_EQ(emitters.pdf_a(0, true), 0.0f);
}

}  // namespace
}  // namespace metrolux
