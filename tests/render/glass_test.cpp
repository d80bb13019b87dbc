// Light through glass in the per-pixel estimators (material/bsdf.h through render/surface_point.h):
// a diffuse floor lit by a square light through a thin glass sheet (window glass) gets exactly
// the light without the sheet times the sheet's transmittance 1 - 2R/(1+R) at each angle (a
// deterministic quadrature over the light), from the path tracer.
#include "metrolux/material/fresnel.h"
#include "metrolux/render/path_tracer.h"

#include "render_test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace metrolux {
namespace {

constexpr float kSide = 1.0f, kHeight = 0.8f, kGlassHeight = 0.4f;
const Rgb kLe{3.0f, 2.0f, 1.0f};

Scene floor_light_and_sheet(bool with_sheet) {
  Scene s = test::floor_under_square_light(test::diffuse(Rgb(0.5f)), kLe, kSide, kHeight);
  if (with_sheet) {
    Material glass;
    glass.name = "window";
    glass.bsdf.type = BsdfType::thin_dielectric;
    glass.bsdf.ior = 1.5f;
    glass.kd = Rgb(0.0f);
    glass.ks = Rgb(0.2f);  // what the solver would carry (unused by the path tracer)
    glass.exponent = 1e4f;
    s.materials.push_back(glass);
    const float g = 1.5f;
    test::add_quad(s.mesh, {-g, -g, kGlassHeight}, {g, -g, kGlassHeight}, {g, g, kGlassHeight}, {-g, g, kGlassHeight},
                   2);
  }
  return s;
}

// E(x) kd/pi through the sheet: midpoint quadrature over the light of Le cos_x cos_y / r^2 times
// the sheet's transmittance at that angle (parallel planes: the same cosine at the sheet).
double through_sheet(float kd, float Le, bool with_sheet, Vec3 x) {
  const int m = 400;
  double sum = 0;
  const double cell = double(kSide) / m;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const Vec3 y{float(-kSide / 2 + (i + 0.5) * cell), float(-kSide / 2 + (j + 0.5) * cell), kHeight};
      const Vec3 d = y - x;
      const double r2 = dot(d, d), c = d.z / std::sqrt(r2);
      double t = 1;
      if (with_sheet) {
        const double R = fresnel_dielectric(float(c), 1.5f);
        t = 1 - 2 * R / (1 + R);
      }
      sum += t * c * c / r2 * cell * cell;
    }
  return kd / kPi * Le * sum;
}

TEST(Glass, ThinSheetPassesLightWithFresnelLoss) {
  for (bool with_sheet : {false, true}) {
    World world(floor_light_and_sheet(with_sheet));
    PathTracerOptions opt;
    opt.max_depth = with_sheet ? 2 : 1;  // the floor, (the sheet,) the light: no interreflection
    const PathTracer tracer(world, opt);
    const Vec3 at{0.1f, -0.05f, 0.0f};
    const auto p = test::find_patch(world, at);
    ASSERT_LT(p.patch, world.patch_count());
    const SurfacePoint x = make_surface_point(world, uint32_t(p.patch), p.b1, p.b2, true);
    const Vec3 wo = normalize(Vec3{0.3f, 0.2f, 1.0f});
    Rng rng(11, 3);
    const int n = 60000;
    double sum = 0, sq = 0;
    for (int i = 0; i < n; ++i) {
      const double L = tracer.outgoing_radiance(x, wo, rng, false).r;
      sum += L;
      sq += L * L;
    }
    const double mean = sum / n, se = std::sqrt(std::max(0.0, sq / n - mean * mean) / (n - 1));
    const double exact = through_sheet(0.5f, kLe.r, with_sheet, x.position);
    EXPECT_LT(se, 0.02 * exact) << "with sheet " << with_sheet;
    EXPECT_NEAR(mean, exact, 5 * se) << "with sheet " << with_sheet;
    if (with_sheet) {  // the sheet's loss is its reflectance near normal incidence, ~8%
      const double open = through_sheet(0.5f, kLe.r, false, x.position);
      EXPECT_GT(exact / open, 0.88);
      EXPECT_LT(exact / open, 0.93);
    }
  }
}

// Glass and mirrors in a closed box: the world knows which materials transmit (the render
// layer lets their samples cross the surface) and that neither is exactly diffuse (so the final
// gather's SolutionGather never stops a path on them: render/gather.cpp).
TEST(Glass, TransmittersAndMirrorsAreKnownToTheWorld) {
  Scene s = test::closed_box_with_light(3, Rgb(8.0f));
  Material glass;
  glass.name = "glass";
  glass.bsdf.type = BsdfType::dielectric;
  glass.ks = Rgb(0.1f);
  glass.kd = Rgb(0.0f);
  glass.exponent = 1e4f;
  Material mirror = glass;
  mirror.name = "mirror";
  mirror.bsdf.type = BsdfType::conductor;
  s.materials.push_back(glass);
  s.materials.push_back(mirror);
  const uint32_t g = uint32_t(s.materials.size() - 2), m = g + 1;
  // A glass slab floating in the box (both sides) and a mirror on the back wall's lower part.
  auto slab = [&](float y0, float y1) {
    test::add_quad(s.mesh, {0.3f, y0, 0.3f}, {0.3f, y0, 0.7f}, {0.7f, y0, 0.7f}, {0.7f, y0, 0.3f}, g);  // -y
    test::add_quad(s.mesh, {0.3f, y1, 0.3f}, {0.7f, y1, 0.3f}, {0.7f, y1, 0.7f}, {0.3f, y1, 0.7f}, g);  // +y
  };
  slab(0.4f, 0.5f);
  test::add_quad(s.mesh, {0.2f, 0.1f, 0.01f}, {0.8f, 0.1f, 0.01f}, {0.8f, 0.4f, 0.01f}, {0.2f, 0.4f, 0.01f}, m);
  World world(s);
  EXPECT_TRUE(world.brdfs().transmits(g));
  EXPECT_FALSE(world.brdfs().transmits(m));
  EXPECT_FALSE(world.brdfs().material(m).is_exactly_diffuse());
  EXPECT_FALSE(world.brdfs().material(g).is_exactly_diffuse());
  EXPECT_TRUE(world.brdfs().material(0).is_exactly_diffuse());
  size_t glass_patches = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) glass_patches += world.material_id(p) == g;
  EXPECT_EQ(glass_patches, 4u);
}

}  // namespace
}  // namespace metrolux
