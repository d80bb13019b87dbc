// The solver's reflection of exact glossy materials at every incidence (docs/DESIGN.md §2.4 "The
// albedo per incidence"): a tall closed shaft lit by a small lamp at its top, its four walls a
// varnish (coated diffuse, GGX alpha 0.1, as the staircase's paint and wood) or a rough metal,
// floor and ceiling Lambertian. The lamp's light meets the walls near grazing, where the exact
// materials reflect far more than the Phong fit's kd + ks g_n(cos) (which falls like cos); the
// final gather reads the solution on the floor and the ceiling (the walls it bounces on), so
// light the solver loses at the walls makes the default image dark. Default method (Metropolis,
// final gather) against the path tracer: the whole image's mean within 2% + 4 sigma (sigma
// 0.5-0.6%), 4 x 4 blocks of 8 x 8 pixels within 8% + 4 sigma. Measured here: 0.988 (varnish)
// and 1.000 (metal). With the CLI on the same shaft (64 x 64, default settings, against
// --method path --spp 512): before the solver followed the exact albedo 0.941 and 0.926, after
// 0.978 and 1.004.
#include "metrolux/material/conductors.h"
#include "metrolux/material/phong_fit.h"

#include "image_pass_test_util.h"
#include "render_test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace metrolux::test {
namespace {

constexpr float kHeight = 4.0f;

// The shaft [0,1] x [0,kHeight] x [0,1], every face's front inward; the lamp (0.3 x 0.3,
// radiance 100) just under the ceiling, emitting down. Materials: 0 floor and ceiling
// (Lambert 0.579), 1 the walls (`walls`, fitted as load_scene fits), 2 the lamp.
Scene shaft(const BsdfParams& walls) {
  Scene s;
  s.name = "shaft";
  Material lambert;
  lambert.name = "white";
  lambert.bsdf.type = BsdfType::lambert;
  lambert.bsdf.albedo = Rgb(0.578596f);
  Material wall;
  wall.name = "walls";
  wall.bsdf = walls;
  s.materials = {lambert, wall, diffuse(Rgb{0.0f}, Rgb{100.0f})};
  fit_exact_materials(s.materials);
  const float H = kHeight;
  add_quad(s.mesh, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, 0);  // floor
  add_quad(s.mesh, {0, H, 0}, {1, H, 0}, {1, H, 1}, {0, H, 1}, 0);  // ceiling
  add_quad(s.mesh, {0, 0, 0}, {0, H, 0}, {0, H, 1}, {0, 0, 1}, 1);  // x = 0
  add_quad(s.mesh, {1, 0, 0}, {1, 0, 1}, {1, H, 1}, {1, H, 0}, 1);  // x = 1
  add_quad(s.mesh, {0, 0, 0}, {1, 0, 0}, {1, H, 0}, {0, H, 0}, 1);  // z = 0
  add_quad(s.mesh, {0, 0, 1}, {0, H, 1}, {1, H, 1}, {1, 0, 1}, 1);  // z = 1
  const float a = 0.35f, b = 0.65f, y = H - 0.001f;
  add_quad(s.mesh, {a, y, a}, {b, y, a}, {b, y, b}, {a, y, b}, 2);
  return s;
}

BsdfParams varnish() {
  BsdfParams p;
  p.type = BsdfType::coated_diffuse;
  p.ior = 1.5f;
  p.alpha = 0.1f;
  p.albedo = Rgb(0.578596f);
  return p;
}

BsdfParams rough_metal() {
  BsdfParams p;
  p.type = BsdfType::conductor;
  p.alpha = 0.1f;
  const ComplexIor c = *named_conductor("VN");
  p.eta = c.eta;
  p.k = c.k;
  p.albedo = Rgb(1.0f);
  return p;
}

struct WallCase {
  const char* name;
  BsdfParams (*walls)();
};

class SolverAlbedo : public ::testing::TestWithParam<WallCase> {};

TEST_P(SolverAlbedo, ShaftAgreesWithThePathTracer) {
  const WallCase wc = GetParam();
  WorldOptions wo;
  wo.tessellation.target_patches = 3000;
  const World w(shaft(wc.walls()), wo);
  Camera cam;
  cam.eye = {0.5f, 0.6f, 0.95f};
  cam.target = {0.3f, 0.0f, 0.2f};
  cam.fov_y_deg = 70.0f;
  cam = with_size(cam, 32, 32);
  const FilmResult ref = path_reference(w, cam, 256, 11);
  SolverOptions so;
  so.rays = 1'000'000;
  so.threads = 2;
  ImagePassOptions po;
  po.spp = 16;
  const PassRun run = solve_and_compose(w, cam, so, po, 3);
  const BlockComparison c = compare_blocks(run.image, ref, 8, 0.08);
  std::printf("%s: default/path %.4f (path sigma %.4f), %d of %d blocks off\n", wc.name, c.image_mean / c.path_mean,
              c.path_sigma / c.path_mean, c.failed, c.blocks);
  EXPECT_LT(std::abs(c.image_mean - c.path_mean), 0.02 * c.path_mean + 4 * c.path_sigma);
  EXPECT_EQ(c.failed, 0) << "blocks off (printed above)";
}

INSTANTIATE_TEST_SUITE_P(Walls, SolverAlbedo,
                         ::testing::Values(WallCase{"varnish", varnish}, WallCase{"rough_metal", rough_metal}),
                         [](const ::testing::TestParamInfo<WallCase>& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace metrolux::test
