// Point and spot lights (scene/point_light.h, docs/DESIGN.md §2.7) against closed forms and the
// path tracer: a point light at height h over a Lambertian plane gives rho I h / (pi r^3) (the
// inverse-square law times the cosine), per pixel in the image pass and the path tracer and per
// patch in the solution; a spot's cone edge: full intensity inside the inner cone, nothing
// outside the outer; a room lit by a lamp: the default image against the path tracer.
#include "image_pass_test_util.h"

#include "metrolux/scene/builtin_scenes.h"
#include "metrolux/scene/lights.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace metrolux {
namespace {

constexpr float kRho = 0.5f, kH = 1.0f, kI = 4.0f;
constexpr float kCamH = 3.0f, kFov = 40.0f;
constexpr int kN = 16;

Scene plane_with(const PointLight& light) {
  Scene s;
  s.name = "plane";
  const float e = 4.0f;
  s.mesh.positions = {{-e, 0, -e}, {e, 0, -e}, {e, 0, e}, {-e, 0, e}};
  s.mesh.triangles = {{0, 2, 1}, {0, 3, 2}};  // winding normal +y
  s.mesh.material_ids = {0, 0};
  Material m;
  m.name = "grey";
  m.kd = Rgb(kRho);
  s.materials = {m};
  s.point_lights = {light};
  return s;
}

Camera looking_down() {
  Camera c;
  c.eye = {0, kCamH, 0};
  c.target = {0, 0, 0};
  c.up = {0, 0, 1};
  c.fov_y_deg = kFov;
  c.width = c.height = kN;
  return c;
}

// The ground point (distance from the origin) of pixel (i, j)'s centre: the camera looks straight
// down at a plane parallel to its image plane, so the map is linear (and symmetric about the
// centre, so its signs do not matter here).
float ground_radius(int i, int j) {
  const float t = std::tan(0.5f * kFov * kPi / 180.0f) * kCamH;
  const float u = ((i + 0.5f) / kN * 2 - 1) * t, v = ((j + 0.5f) / kN * 2 - 1) * t;
  return std::sqrt(u * u + v * v);
}

// rho/pi * I cos / r^2 at ground radius g under a light at height kH: rho I kH / (pi r^3).
double closed_form(float g, double falloff = 1.0) {
  const double r = std::sqrt(double(g) * g + double(kH) * kH);
  return kRho * kI * falloff * kH / (M_PI * r * r * r);
}

TEST(PointLight, InverseSquareLawOnAPlane) {
  PointLight light;
  light.name = "lamp";
  light.position = {0, kH, 0};
  light.intensity = Rgb{kI};
  check_point_light(light);
  WorldOptions wo;
  wo.tessellation.target_patches = 4096;
  World world(plane_with(light), wo);
  const Camera camera = looking_down();
  SolverOptions so;
  so.rays = 200000;
  so.threads = 2;
  ImagePassOptions po;
  po.spp = 16;
  po.threads = 2;
  const test::PassRun run = test::solve_and_compose(world, camera, so, po, 3);
  PathTracerOptions pt;
  pt.film.spp = 16;
  pt.film.seed = 3;
  pt.film.threads = 2;
  const Image traced = PathTracer(world, pt).render(camera).image;
  // Per pixel: the pixel's footprint (about 0.07 wide) changes 1/r^3 by well under 1% near the
  // axis and up to ~2% at the edge; a delta light has no sampling noise but the pixel's own.
  double worst_ip = 0, worst_pt = 0;
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const double expected = closed_form(ground_radius(i, j));
      worst_ip = std::max(worst_ip, std::abs(luminance(run.image.at(i, j)) / expected - 1));
      worst_pt = std::max(worst_pt, std::abs(luminance(traced.at(i, j)) / expected - 1));
    }
  EXPECT_LT(worst_ip, 0.03);
  EXPECT_LT(worst_pt, 0.03);
  // The solution: each patch's top side against the closed form at its centroid (patches of
  // about 0.18 m at 4096 over 64 m^2; the law's curvature there is a few percent below the lamp).
  const RadianceState state = solve(world, [] {
    SolverOptions o;
    o.rays = 100000;
    return o;
  }());
  double worst = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (world.is_sky(p)) continue;
    const PatchGeometry g = world.patch(p);
    const Vec3 c = g.point(1.0f / 3, 1.0f / 3);
    const float gr = std::sqrt(c.x * c.x + c.z * c.z);
    if (gr > 1.0f) continue;
    const double expected = closed_form(gr);
    worst = std::max(worst, std::abs(luminance(state.main_radiance(side_index(p, true))) / expected - 1));
  }
  EXPECT_LT(worst, 0.06);
  // Nothing reaches the plane's underside.
  for (size_t p = 0; p < world.patch_count(); ++p) ASSERT_EQ(luminance(world.point_direct(side_index(p, false))), 0.0f);
}

TEST(PointLight, SpotConeEdge) {
  PointLight light;
  light.name = "spot";
  light.position = {0, kH, 0};
  light.intensity = Rgb{kI};
  light.spot = true;
  light.axis = {0, -1, 0};
  light.inner_deg = 20.0f;
  light.outer_deg = 30.0f;
  check_point_light(light);
  World world(plane_with(light));
  const Camera camera = looking_down();
  PathTracerOptions pt;
  pt.film.spp = 64;
  pt.film.seed = 5;
  pt.film.threads = 2;
  const Image traced = PathTracer(world, pt).render(camera).image;
  ImagePassOptions po;
  po.spp = 64;
  po.threads = 2;
  SolverOptions so;
  so.rays = 100000;
  const test::PassRun run = test::solve_and_compose(world, camera, so, po, 5);
  int inside = 0, outside = 0;
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) {
      const float g = ground_radius(i, j);
      const float a = std::atan2(g, kH) * 180.0f / kPi;  // the angle from the spot's axis
      const float pixel_deg = 2.5f;                      // a pixel's footprint in that angle, generously
      for (const Image* img : {&traced, &run.image}) {
        const double L = luminance(img->at(i, j));
        if (a < light.inner_deg - pixel_deg) {
          EXPECT_NEAR(L, closed_form(g), 0.03 * closed_form(g)) << i << "," << j;
          ++inside;
        } else if (a > light.outer_deg + pixel_deg) {
          // Nothing but the pixel filter's tail of samples from neighbouring pixels.
          EXPECT_LT(L, 1e-4 * closed_form(0)) << i << "," << j;
          ++outside;
        } else if (a > light.inner_deg + pixel_deg && a < light.outer_deg - pixel_deg) {
          // On the falloff: t^2 of the angle at the pixel centre, within the pixel's spread.
          const double ci = std::cos(light.inner_deg * M_PI / 180), co = std::cos(light.outer_deg * M_PI / 180);
          const double hi =
              std::pow(std::clamp((std::cos((a - pixel_deg) * M_PI / 180) - co) / (ci - co), 0.0, 1.0), 2);
          const double lo =
              std::pow(std::clamp((std::cos((a + pixel_deg) * M_PI / 180) - co) / (ci - co), 0.0, 1.0), 2);
          EXPECT_GE(L, 0.97 * closed_form(g, lo)) << i << "," << j;
          EXPECT_LE(L, 1.03 * closed_form(g, hi)) << i << "," << j;
        }
      }
    }
  EXPECT_GT(inside, 20);
  EXPECT_GT(outside, 40);
}

// The window room with no sky, lit by one lamp under the ceiling: the default image (solver +
// final gather, both methods) against the path tracer, whole-image mean and 12 x 12 blocks.
TEST(PointLight, LampInARoomAgreesWithThePathTracer) {
  builtin::WindowRoomOptions o;
  o.opening_fraction = 0.05f;
  Scene scene = builtin::window_room(o);
  scene.sky.reset();
  PointLight lamp;
  lamp.name = "lamp";
  lamp.position = {2.0f, 2.4f, 3.0f};
  lamp.intensity = Rgb{3.0f, 2.5f, 2.0f};
  check_point_light(lamp);
  scene.point_lights = {lamp};
  WorldOptions wo;
  wo.tessellation.target_patches = 8000;
  const World w(scene, wo);
  const Camera cam = test::with_size(scene.camera, 48, 36);
  const FilmResult ref = test::path_reference(w, cam, 128, 11);
  for (SolverMethod method : {SolverMethod::metropolis, SolverMethod::shooting}) {
    SolverOptions so;
    so.method = method;
    so.rays = 1'000'000;
    so.threads = 2;
    ImagePassOptions po;
    po.spp = 16;
    const test::PassRun run = test::solve_and_compose(w, cam, so, po, 3);
    const test::BlockComparison c = test::compare_blocks(run.image, ref, 12, 0.06);
    const int failed = c.failed, blocks = c.blocks;
    const double pt_mean = c.path_mean, ip_mean = c.image_mean, sigma = c.path_sigma;
    std::printf("%s: default/path %.4f (path sigma %.4f), %d of %d blocks off\n", to_string(method), ip_mean / pt_mean,
                sigma / pt_mean, failed, blocks);
    EXPECT_EQ(failed, 0) << to_string(method);
    EXPECT_LT(std::abs(ip_mean - pt_mean), 0.03 * pt_mean + 4 * sigma) << to_string(method);
  }
}

}  // namespace
}  // namespace metrolux
