// The uniform sky (scene/lights.h) against its closed form: a convex diffuse object of albedo
// rho alone under a sky of radiance L sees L from every direction of its outer hemisphere and
// nothing of itself, so its outgoing radiance is rho * L everywhere, exactly (no interreflection);
// a plane too, on both sides. Checked for the solver's patch solution (both methods), the image
// pass and the path tracer, with fixed seeds and tolerances well above their noise.
#include "image_pass_test_util.h"

#include "metrolux/scene/lights.h"
#include "metrolux/scene/shape_builder.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

constexpr float kRho = 0.5f;
const Rgb kSky{1.0f, 0.5f, 0.25f};

Material grey() {
  Material m;
  m.name = "grey";
  m.kd = Rgb(kRho);
  return m;
}

Scene sphere_under_sky() {
  Scene s;
  s.name = "sphere_under_sky";
  shapes::MeshBuilder b(false);
  b.icosphere({0, 0, 0}, 1.0f, 2, /*inward=*/false, [](Vec3) { return 0u; });
  s.mesh = b.take();
  s.materials = {grey()};
  s.sky = kSky;
  return s;
}

Scene plane_under_sky() {
  Scene s;
  s.name = "plane_under_sky";
  s.mesh.positions = {{-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}};
  s.mesh.triangles = {{0, 2, 1}, {0, 3, 2}};  // winding normal +y
  s.mesh.material_ids = {0, 0};
  s.materials = {grey()};
  s.sky = kSky;
  return s;
}

Camera looking_at_origin(Vec3 eye) {
  Camera c;
  c.eye = eye;
  c.target = {0, 0, 0};
  c.up = std::abs(eye.y) > 0.9f * length(eye) ? Vec3{0, 0, 1} : Vec3{0, 1, 0};
  c.fov_y_deg = 40;
  c.width = c.height = 16;
  return c;
}

// Mean over the object's (non-sky) sides that receive light, by area, of main_radiance / (rho L)
// per channel, and the largest deviation of a single side (in units of rho L, luminance).
struct SideCheck {
  Rgb mean_ratio{0.0f};
  double worst = 0;
  size_t sides = 0;
};
SideCheck check_sides(const World& world, const RadianceState& state, bool both_sides) {
  SideCheck c;
  Rgbd sum;
  double area = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (world.material(p).name == kSkyMaterialName) continue;
    for (bool front : {true, false}) {
      if (!front && !both_sides) continue;
      const Rgb L = state.main_radiance(side_index(p, front));
      const float a = world.patch(p).area;
      sum += Rgb{L.r / (kRho * kSky.r), L.g / (kRho * kSky.g), L.b / (kRho * kSky.b)} * a;
      area += a;
      c.worst = std::max(c.worst, std::abs(luminance(L) / (kRho * luminance(kSky)) - 1.0));
      ++c.sides;
    }
  }
  c.mean_ratio = sum.to_rgb(1.0 / area);
  return c;
}

TEST(Sky, EnclosureIsClosedInwardAndNeverSplit) {
  Scene s = sphere_under_sky();
  const Vec3 eye{0, 0, 5};
  ASSERT_TRUE(add_sky_enclosure(s, {eye}));
  EXPECT_FALSE(add_sky_enclosure(s, {eye}));  // once only
  ASSERT_EQ(s.unsplit_materials.size(), 1u);
  const uint32_t sky = s.unsplit_materials[0];
  EXPECT_EQ(s.materials[sky].name, kSkyMaterialName);
  EXPECT_FALSE(max_component(s.materials[sky].kd) > 0);
  // Every sky face has the object's vertices and the eye strictly on its inner (winding) side.
  for (size_t t = 0; t < s.mesh.triangle_count(); ++t) {
    if (s.mesh.material_ids[t] != sky) continue;
    const Vec3 n = normalize(s.mesh.cross_normal(t)), p0 = s.mesh.vertex(t, 0);
    EXPECT_GT(dot(eye - p0, n), 0.0f);
    for (size_t u = 0; u < s.mesh.triangle_count(); ++u) {
      if (s.mesh.material_ids[u] == sky) continue;
      for (int k = 0; k < 3; ++k) ASSERT_GT(dot(s.mesh.vertex(u, k) - p0, n), 0.0f);
    }
  }
  // Tessellating to many patches splits the object, never the sky.
  const size_t sky_triangles = 320;
  WorldOptions wo;
  wo.tessellation.target_patches = 4000;
  World world(std::move(s), wo);
  size_t sky_patches = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) sky_patches += world.material_id(p) == sky;
  EXPECT_EQ(sky_patches, sky_triangles);
  EXPECT_GE(world.patch_count(), 3900u);
}

TEST(Sky, SphereSolverGivesRhoTimesSky) {
  World world(sphere_under_sky());
  for (SolverMethod method : {SolverMethod::metropolis, SolverMethod::shooting}) {
    SolverOptions so;
    so.method = method;
    so.rays = 400000;
    so.seed = 11;
    const RadianceState state = solve(world, so);
    const SideCheck c = check_sides(world, state, /*both_sides=*/false);
    EXPECT_NEAR(c.mean_ratio.r, 1.0, 0.03) << to_string(method);
    EXPECT_NEAR(c.mean_ratio.g, 1.0, 0.03) << to_string(method);
    EXPECT_NEAR(c.mean_ratio.b, 1.0, 0.03) << to_string(method);
    EXPECT_LT(c.worst, 0.35) << to_string(method);
    // The inside of the closed sphere receives nothing.
    for (size_t p = 0; p < world.patch_count(); ++p) {
      if (world.material(p).name == kSkyMaterialName) continue;
      ASSERT_EQ(luminance(state.main_radiance(side_index(p, false))), 0.0f);
    }
  }
}

TEST(Sky, PlaneSolverGivesRhoTimesSkyOnBothSides) {
  World world(plane_under_sky());
  SolverOptions so;
  so.rays = 200000;
  so.seed = 5;
  const RadianceState state = solve(world, so);
  const SideCheck c = check_sides(world, state, /*both_sides=*/true);
  EXPECT_EQ(c.sides, 4u);
  EXPECT_NEAR(luminance(c.mean_ratio), 1.0, 0.03);
  EXPECT_LT(c.worst, 0.06);
}

// The pixels that see the object: rho * L from the image pass and from the path tracer; the
// pixels that see the sky: L.
TEST(Sky, ImagePassAndPathTracerGiveRhoTimesSky) {
  Scene scene = sphere_under_sky();
  const Camera camera = looking_at_origin({0, 0, 4});
  add_sky_enclosure(scene, {camera.eye});
  World world(std::move(scene));
  SolverOptions so;
  so.rays = 200000;
  ImagePassOptions po;
  po.spp = 16;
  po.direct_samples = 4;
  po.threads = 2;
  const test::PassRun run = test::solve_and_compose(world, camera, so, po, 3);
  PathTracerOptions pt;
  pt.film.spp = 256;
  pt.film.seed = 3;
  pt.film.threads = 2;
  const Image traced = PathTracer(world, pt).render(camera).image;
  // The centre 6 x 6 pixels (within 7.5 degrees of the axis) see the sphere (radius 14.5 degrees),
  // the corners (28 degrees) the sky.
  for (const Image* image : {&run.image, &traced}) {
    Rgbd sum;
    for (int y = 5; y < 11; ++y)
      for (int x = 5; x < 11; ++x) sum += image->at(x, y);
    const Rgb mean = sum.to_rgb(1.0 / 36.0);
    EXPECT_NEAR(mean.r, kRho * kSky.r, 0.03 * kRho * kSky.r);
    EXPECT_NEAR(mean.g, kRho * kSky.g, 0.03 * kRho * kSky.g);
    EXPECT_NEAR(mean.b, kRho * kSky.b, 0.03 * kRho * kSky.b);
  }
  // The diffuse-indirect part is zero: nothing light reaches the sphere has been reflected.
  EXPECT_EQ(test::image_mean(run.diffuse), 0.0);
  // A corner pixel sees the sky itself: exactly L.
  EXPECT_FLOAT_EQ(run.image.at(0, 0).g, kSky.g);
  EXPECT_FLOAT_EQ(traced.at(0, 0).g, kSky.g);
}

}  // namespace
}  // namespace metrolux
