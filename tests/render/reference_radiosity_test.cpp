// Deterministic radiosity reference (solver/reference_radiosity.h).
#include "metrolux/solver/reference_radiosity.h"

#include "metrolux/scene/builtin.h"
#include "render_test_scenes.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

// Furnace: every ray from an inside side lands on an inside side, so the row sums of F are
// exactly 1 and B = 1 + 0.5 B = 2 on every emitting (inside) side, to the solver's tolerance,
// whatever the ray noise. Sides that do not emit see nothing (outside of the closed cube): their
// rays all escape and their radiance is 0.
void check_furnace(const std::string& name) {
  SCOPED_TRACE(name);
  World world(make_builtin_scene(name));
  const RadiosityReference ref = solve_reference_radiosity(world, 64, 1);
  ASSERT_EQ(ref.radiance.size(), 2 * world.patch_count());
  int emitting = 0;
  for (size_t p = 0; p < world.patch_count(); ++p)
    for (bool front : {true, false}) {
      const size_t s = side_index(p, front);
      if (world.material(p).emits_from(front)) {
        ++emitting;
        EXPECT_EQ(ref.escaped[s], 0.0f) << "side " << s;
        for (int c = 0; c < 3; ++c) {
          EXPECT_NEAR(ref.radiance[s][c], 2.0, 1e-3) << "side " << s;
          EXPECT_NEAR(ref.reflected[s][c], 1.0, 1e-3) << "side " << s;
        }
      } else {
        EXPECT_EQ(ref.escaped[s], 1.0f) << "side " << s;
        EXPECT_EQ(ref.radiance[s], Rgb{0.0f});
      }
    }
  EXPECT_EQ(emitting, static_cast<int>(world.patch_count()));  // one (inner) side per patch
}

TEST(ReferenceRadiosity, FurnaceIsTwoOnEverySide) { check_furnace("furnace"); }

// Closed enclosures with uniform albedo 0.5 and any emission layout: the total outgoing power is
// Phi_e / (1 - 0.5) (docs/DESIGN.md §11.2). With estimated form factors reciprocity A_s F_st = A_t F_ts
// holds only up to ray noise, so the balance holds to the relative error of the form factors
// (1000-4000 rays per side over hundreds of sides: well below 1%).
void check_power_balance(const std::string& name, int rays_per_side) {
  SCOPED_TRACE(name);
  World world(make_builtin_scene(name));
  const RadiosityReference ref = solve_reference_radiosity(world, rays_per_side, 1);
  double out = 0, emitted = 0;
  for (size_t p = 0; p < world.patch_count(); ++p)
    for (bool front : {true, false}) {
      const size_t s = side_index(p, front);
      const double a = world.patch(p).area;
      out += a * ref.radiance[s].g;
      if (world.material(p).emits_from(front)) emitted += a * world.material(p).Le.g;
      if (!front) {
        EXPECT_EQ(ref.radiance[s], Rgb{0.0f}) << "outside of a closed enclosure is dark";
      }
    }
  ASSERT_GT(emitted, 0.0);
  EXPECT_NEAR(out, 2 * emitted, 0.01 * 2 * emitted);
}

TEST(ReferenceRadiosity, LShapePowerBalance) { check_power_balance("furnace_lshape", 4096); }
TEST(ReferenceRadiosity, SpherePowerBalance) { check_power_balance("furnace_sphere", 1024); }

// Two parallel unit squares at distance d facing each other, the rest open: the form factor
// between them is the analytic parallel-squares value (Howell C-11 for two plates), so the
// reflected radiance of a black-emitter-facing diffuse plate is kd * Le * F.
TEST(ReferenceRadiosity, ParallelSquaresMatchAnalyticFormFactor) {
  Scene s;
  s.materials = {test::diffuse(Rgb{0.5f}), test::diffuse(Rgb{0.0f}, Rgb{1.0f})};
  const float d = 1.0f;
  test::add_quad(s.mesh, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0);  // receiver, front +z
  test::add_quad(s.mesh, {0, 0, d}, {0, 1, d}, {1, 1, d}, {1, 0, d}, 1);  // emitter, front -z
  World world(std::move(s));
  const RadiosityReference ref = solve_reference_radiosity(world, 40000, 2);
  // Parallel equal squares of side a at distance c: X = Y = a/c,
  // F = 2/(pi X Y) { ln sqrt((1+X^2)(1+Y^2)/(1+X^2+Y^2)) + X sqrt(1+Y^2) atan(X/sqrt(1+Y^2))
  //                  + Y sqrt(1+X^2) atan(Y/sqrt(1+X^2)) - X atan X - Y atan Y }.
  const double X = 1.0 / d, Y = X;
  const double F =
      2 / (M_PI * X * Y) *
      (std::log(std::sqrt((1 + X * X) * (1 + Y * Y) / (1 + X * X + Y * Y))) +
       X * std::sqrt(1 + Y * Y) * std::atan(X / std::sqrt(1 + Y * Y)) +
       Y * std::sqrt(1 + X * X) * std::atan(Y / std::sqrt(1 + X * X)) - X * std::atan(X) - Y * std::atan(Y));
  ASSERT_NEAR(F, 0.1998, 1e-3);  // tabulated value for X = Y = 1
  // Area-weighted mean over the receiver's two triangles (equal areas) of the reflected part.
  double reflected = 0, emitted_side = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (world.material(p).is_emissive()) {
      emitted_side += ref.radiance[side_index(p, true)].r / 2;
    } else {
      reflected += ref.reflected[side_index(p, true)].r / 2;
    }
  }
  // Binomial error of a hit fraction ~0.2 from 40000 stratified rays per side: < 0.002 each.
  EXPECT_NEAR(reflected, 0.5 * F, 0.5 * 0.006);
  // The emitter is black (kd = 0): its emitting side is exactly Le.
  EXPECT_NEAR(emitted_side, 1.0, 1e-6);
}

TEST(ReferenceRadiosity, DeterministicForSeedAndThreads) {
  World world(test::closed_box_with_light(3, Rgb{5.0f}));
  RadiosityOptions o;
  o.rays_per_side = 256;
  o.seed = 4;
  o.threads = 1;
  const RadiosityReference a = solve_reference_radiosity(world, o);
  o.threads = 2;
  const RadiosityReference b = solve_reference_radiosity(world, o);
  EXPECT_TRUE(a.radiance == b.radiance);
  o.seed = 5;
  const RadiosityReference c = solve_reference_radiosity(world, o);
  EXPECT_FALSE(a.radiance == c.radiance);
  EXPECT_LE(a.max_change, 1e-10);
}

}  // namespace
}  // namespace metrolux
