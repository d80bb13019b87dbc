// Lights at infinity (scene/environment.h, docs/DESIGN.md §2.6) against closed forms and the
// path tracer, for the solver's patch solution, the image pass and the path tracer:
//   - a plane under a constant 8x4 image gives what the uniform sky gives (rho L);
//   - a Lambertian plane under an image with one bright texel: rho E / pi, E the direct integral
//     of L(d) cos over the upper hemisphere, texel by texel;
//   - a plane under a sun: rho E cos(theta) / pi;
//   - a room lit by a sun and a sky through its window: the default image (solver + final
//     gather) against the path tracer.
#include "image_pass_test_util.h"

#include "metrolux/scene/builtin_scenes.h"
#include "metrolux/scene/lights.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace metrolux {
namespace {

using test::PassRun;

constexpr float kRho = 0.5f;

Scene plane() {
  Scene s;
  s.name = "plane";
  s.mesh.positions = {{-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}};
  s.mesh.triangles = {{0, 2, 1}, {0, 3, 2}};  // winding normal +y
  s.mesh.material_ids = {0, 0};
  Material m;
  m.name = "grey";
  m.kd = Rgb(kRho);
  s.materials = {m};
  return s;
}

Camera looking_down() {
  Camera c;
  c.eye = {0, 3, 0};
  c.target = {0, 0, 0};
  c.up = {0, 0, 1};
  c.fov_y_deg = 40;
  c.width = c.height = 16;
  return c;
}

// Luminance mean of the centre 8 x 8 pixels (they see the plane's top).
double centre_mean(const Image& img) {
  double s = 0;
  for (int y = 4; y < 12; ++y)
    for (int x = 4; x < 12; ++x) s += luminance(img.at(x, y));
  return s / 64.0;
}

// Luminance of the top side's solution, area-weighted over the plane's patches.
double top_solution(const World& world, const RadianceState& state) {
  double sum = 0, area = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (world.is_sky(p)) continue;
    sum += luminance(state.main_radiance(side_index(p, true))) * world.patch(p).area;
    area += world.patch(p).area;
  }
  return sum / area;
}

struct Readings {
  double solution = 0, image = 0, traced = 0;
};

Readings read_plane(Scene scene, uint64_t seed, size_t rays = 300000) {
  const Camera camera = looking_down();
  add_sky_enclosure(scene, {camera.eye});
  WorldOptions wo;
  wo.tessellation.target_patches = 32;
  World world(std::move(scene), wo);
  SolverOptions so;
  so.rays = rays;
  so.threads = 2;
  ImagePassOptions po;
  po.spp = 16;
  po.threads = 2;
  const PassRun run = test::solve_and_compose(world, camera, so, po, seed);
  SolverOptions so2 = so;
  so2.seed = seed;
  const RadianceState state = solve(world, so2);
  PathTracerOptions pt;
  pt.film.spp = 64;
  pt.film.seed = seed;
  pt.film.threads = 2;
  const Image traced = PathTracer(world, pt).render(camera).image;
  return {top_solution(world, state), centre_mean(run.image), centre_mean(traced)};
}

TEST(EnvironmentLight, ConstantImageEqualsTheUniformSky) {
  const Rgb L{1.0f, 0.5f, 0.25f};
  Scene a = plane();
  a.sky = L;
  Scene b = plane();
  b.sky_image = std::make_shared<const Image>(Image(8, 4, L));
  b.sky_image_name = "constant.exr";
  const Readings ra = read_plane(a, 3), rb = read_plane(b, 3);
  const double expected = kRho * luminance(L);
  for (const Readings& r : {ra, rb}) {
    EXPECT_NEAR(r.solution, expected, 0.03 * expected);
    EXPECT_NEAR(r.image, expected, 0.03 * expected);
    EXPECT_NEAR(r.traced, expected, 0.03 * expected);
  }
  EXPECT_NEAR(rb.image, ra.image, 0.03 * expected);
}

// E = int_{d.y > 0} L(d) d.y dw of an equirectangular image, texel by texel (64 x 64
// sub-cells, uniform in cos(theta) and phi, i.e. equal solid angles), luminance.
double upper_irradiance(const Image& img) {
  const int w = img.width, h = img.height, k = 64;
  double E = 0;
  for (int y = 0; y < h; ++y) {
    const double c0 = std::cos(M_PI * y / h), c1 = std::cos(M_PI * (y + 1) / h);
    const double cell = (c0 - c1) * 2 * M_PI / w / (k * k);
    for (int x = 0; x < w; ++x) {
      const double L = luminance(img.at(x, y));
      for (int i = 0; i < k; ++i) {
        const double cos_t = c0 - (i + 0.5) / k * (c0 - c1);  // the same for every phi
        if (cos_t > 0) E += L * cos_t * cell * k;
      }
    }
  }
  return E;
}

TEST(EnvironmentLight, OneBrightTexelAgainstDirectIntegration) {
  Image img(16, 8, Rgb{0.05f});
  img.at(9, 2) = Rgb{200.0f, 150.0f, 100.0f};  // theta in [45, 67.5] degrees
  const double expected = kRho * upper_irradiance(img) / M_PI;
  Scene s = plane();
  s.sky_image = std::make_shared<const Image>(img);
  s.sky_image_name = "bright_texel.exr";
  const Readings r = read_plane(s, 5);
  std::printf("expected %.5g solution %.5g image %.5g traced %.5g\n", expected, r.solution, r.image, r.traced);
  EXPECT_NEAR(r.solution, expected, 0.03 * expected);
  EXPECT_NEAR(r.image, expected, 0.03 * expected);
  EXPECT_NEAR(r.traced, expected, 0.03 * expected);
}

TEST(EnvironmentLight, SunOnAPlaneGivesIrradianceTimesCosine) {
  const float theta = 40.0f * kPi / 180.0f;
  Scene s = plane();
  s.sun = Sun{Vec3{std::sin(theta), std::cos(theta), 0.0f}, Rgb{3.0f, 2.0f, 1.0f}, 0.53f};
  const Readings r = read_plane(s, 7);
  const double expected = kRho * luminance(Rgb{3.0f, 2.0f, 1.0f}) * std::cos(theta) / M_PI;
  std::printf("expected %.5g solution %.5g image %.5g traced %.5g\n", expected, r.solution, r.image, r.traced);
  EXPECT_NEAR(r.solution, expected, 0.03 * expected);
  EXPECT_NEAR(r.image, expected, 0.02 * expected);
  EXPECT_NEAR(r.traced, expected, 0.02 * expected);
}

// The window room (scene/builtin_scenes.h) under a uniform sky and a sun whose light falls
// through the window onto the floor: the default image (solver + final gather, both methods)
// against the path tracer, whole-image mean and 12 x 12 blocks.
TEST(EnvironmentLight, SunThroughAWindowAgreesWithThePathTracer) {
  Scene scene = builtin::window_room();
  scene.sun = Sun{normalize(Vec3{0.15f, 0.5f, -1.0f}), Rgb{20.0f}, 0.53f};
  WorldOptions wo;
  wo.tessellation.target_patches = 8000;
  const World w(scene, wo);
  const Camera cam = test::with_size(scene.camera, 48, 36);
  const FilmResult ref = test::path_reference(w, cam, 256, 11);
  for (SolverMethod method : {SolverMethod::metropolis, SolverMethod::shooting}) {
    SolverOptions so;
    so.method = method;
    so.rays = 2'000'000;
    so.threads = 2;
    ImagePassOptions po;
    po.spp = 16;
    const PassRun run = test::solve_and_compose(w, cam, so, po, 3);
    const test::BlockComparison c = test::compare_blocks(run.image, ref, 12, 0.08);
    const int failed = c.failed, blocks = c.blocks;
    const double pt_mean = c.path_mean, ip_mean = c.image_mean, sigma = c.path_sigma;
    std::printf("%s: default/path %.4f (path sigma %.4f), %d of %d blocks off\n", to_string(method), ip_mean / pt_mean,
                sigma / pt_mean, failed, blocks);
    EXPECT_EQ(failed, 0) << to_string(method);
    EXPECT_LT(std::abs(ip_mean - pt_mean), 0.04 * pt_mean + 4 * sigma) << to_string(method);
  }
}

}  // namespace
}  // namespace metrolux
