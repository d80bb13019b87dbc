// Textures and alpha masks against closed forms (world/surface_texture.h): a textured plane
// under a uniform sky L reflects rho(texel) * L at every point (it sees the sky over its whole
// hemisphere and nothing of itself), in the path tracer and in the image; the solver's patches
// reflect the texture's mean over each patch (checked against a brute-force average); an
// alpha-masked half of a large occluder lets exactly half the sky through to the floor below it
// (solver and path tracer), and rays pass exactly through the masked part; a lamp with an
// emission texture lights the floor below it as a direct integration of Le(texel) says (path
// tracer, image pass and solver), and each of its patches emits the texture's mean over it.
#include "image_pass_test_util.h"
#include "render_test_scenes.h"

#include "metrolux/render/surface_point.h"
#include "metrolux/scene/lights.h"
#include "metrolux/util/rng.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

constexpr float kSky = 1.0f;

// The plane y = 0 over [-1, 1]^2 (front +y), u = (x + 1) / 2, v = (z + 1) / 2.
void add_plane(Scene& s, float half, float y, uint32_t mat) {
  const auto base = static_cast<uint32_t>(s.mesh.positions.size());
  s.mesh.positions.insert(s.mesh.positions.end(),
                          {{-half, y, -half}, {half, y, -half}, {half, y, half}, {-half, y, half}});
  s.mesh.uvs.insert(s.mesh.uvs.end(), {{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  s.mesh.triangles.push_back({base, base + 2, base + 1});  // winding normal +y
  s.mesh.triangles.push_back({base, base + 3, base + 2});
  s.mesh.material_ids.insert(s.mesh.material_ids.end(), {mat, mat});
}

// A texture of w x h grey texels (linear values).
int32_t add_texture(Scene& s, const std::string& key, int w, int h, int channels, const std::vector<float>& texels) {
  return s.textures.get_or_add(key, [&] { return Texture(key, w, h, channels, texels); });
}

// The plane under the sky with kd = its texture's mean and kd_map = the texture (clamped).
Scene textured_plane(int w, int h, const std::vector<float>& grey) {
  Scene s;
  s.name = "textured_plane";
  std::vector<float> rgb;
  for (float g : grey) rgb.insert(rgb.end(), {g, g, g});
  Material m;
  m.name = "textured";
  m.kd_map.id = add_texture(s, "grey", w, h, 3, rgb);
  m.kd_map.wrap_u = m.kd_map.wrap_v = Wrap::clamp;
  m.kd = s.textures[m.kd_map.id].mean().rgb;
  s.materials = {m};
  add_plane(s, 1.0f, 0.0f, 0);
  s.sky = Rgb{kSky};
  return s;
}

// Path-traced outgoing radiance toward +y at the plane's point (x, 0, z).
Rgb traced_at(const World& world, const PathTracer& tracer, Vec3 p, int samples, uint64_t seed) {
  const test::PatchAt at = test::find_patch(world, p);
  EXPECT_LT(at.patch, world.patch_count());
  const SurfacePoint x = make_surface_point(world, uint32_t(at.patch), at.b1, at.b2, true);
  Rng rng(seed, 0);
  Rgbd sum;
  for (int i = 0; i < samples; ++i) sum += tracer.outgoing_radiance(x, {0, 1, 0}, rng, /*include_emission=*/false);
  return sum.to_rgb(1.0 / samples);
}

TEST(Textures, TexturedPlaneUnderSkyReflectsTheTexelTimesTheSky) {
  // Two texels along u: 0.2 (u < 1/2) and 0.8; clamped, so u <= 1/4 is 0.2 and u >= 3/4 is 0.8.
  World world(textured_plane(2, 1, {0.2f, 0.8f}));
  PathTracerOptions pt;
  pt.film.threads = 1;
  const PathTracer tracer(world, pt);
  // (The estimate is not noiseless: the sky is sampled by direction, uniformly over the sphere,
  // with MIS (docs/DESIGN.md §2.6): a relative sigma of about 0.25 per path, 0.4% at 4096.)
  EXPECT_NEAR(traced_at(world, tracer, {-0.7f, 0, 0.3f}, 4096, 1).g, 0.2f * kSky, 0.004f);
  EXPECT_NEAR(traced_at(world, tracer, {0.6f, 0, -0.4f}, 4096, 2).g, 0.8f * kSky, 0.016f);
  // Between the texel centres the bilinear blend: u = 0.4 -> 0.2 + 0.6 (0.4 - 0.25) / 0.5 = 0.38.
  EXPECT_NEAR(traced_at(world, tracer, {-0.2f, 0, 0.1f}, 4096, 3).g, 0.38f * kSky, 0.008f);
}

TEST(Textures, ImageShowsTheTexture) {
  Scene scene = textured_plane(2, 1, {0.2f, 0.8f});
  Camera camera;
  camera.eye = {0, 4, 0};
  camera.target = {0, 0, 0};
  camera.up = {0, 0, 1};
  camera.fov_y_deg = 20;  // the plane fills the view (+-0.7 at the centre line)
  camera.width = camera.height = 16;
  add_sky_enclosure(scene, {camera.eye});
  World world(std::move(scene));
  SolverOptions so;
  so.rays = 100000;
  ImagePassOptions po;
  po.spp = 4;
  po.threads = 2;
  const test::PassRun run = test::solve_and_compose(world, camera, so, po, 5);
  // The two outer columns on each side (|x| >= 0.53: u <= 1/4 or >= 3/4): 0.2 L on one side,
  // 0.8 L on the other.
  Rgbd left, right;
  for (int y = 4; y < 12; ++y)
    for (int x = 0; x < 2; ++x) {
      left += run.image.at(x, y);
      right += run.image.at(15 - x, y);
    }
  const float a = float(left.g / 16), b = float(right.g / 16);
  const float lo = std::min(a, b), hi = std::max(a, b);
  EXPECT_NEAR(lo, 0.2f * kSky, 0.01f);
  EXPECT_NEAR(hi, 0.8f * kSky, 0.03f);
}

TEST(Textures, PatchTintIsTheTextureMeanOverThePatch) {
  Rng rng(3, 0);
  std::vector<float> grey(16 * 8);
  for (float& g : grey) g = 0.05f + 0.9f * rng.uniform();
  Scene scene = textured_plane(16, 8, grey);
  const Texture texture = scene.textures[0];
  const float kd = scene.materials[0].kd.g;
  WorldOptions wo;
  wo.tessellation.target_patches = 1000;  // with the sky's 320 triangles
  World world(std::move(scene), wo);
  size_t checked = 0;
  double worst = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (world.material(p).name != "textured") continue;
    // Brute force: the texel at 4000 uniform points of the patch (barycentrics -> UV).
    const auto& tri = world.mesh().triangles[p];
    const Vec2 a = world.mesh().uvs[tri[0]], b = world.mesh().uvs[tri[1]], c = world.mesh().uvs[tri[2]];
    double sum = 0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
      float s = rng.uniform(), t = rng.uniform();
      if (s + t > 1) s = 1 - s, t = 1 - t;
      sum += texture.sample(a * (1 - s - t) + b * s + c * t, 0, Wrap::clamp, Wrap::clamp).rgb.g;
    }
    const double brute = sum / n;
    worst = std::max(worst, std::abs(double(kd * world.textures().patch_tint(uint32_t(p)).kd.g) - brute));
    ++checked;
  }
  EXPECT_GE(checked, 250u);
  EXPECT_LT(worst, 0.02);

  // The solver: each patch's reflected radiance is its own mean albedo times L (within noise),
  // so the spread of the patches' radiance follows the texture.
  SolverOptions so;
  so.rays = 400000;
  so.seed = 9;
  const RadianceState state = solve(world, so);
  double num = 0, den = 0, err = 0, err_mean = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (world.material(p).name != "textured") continue;
    const double expected = kd * world.textures().patch_tint(uint32_t(p)).kd.g * kSky;
    const double got = state.main_radiance(side_index(p, true)).g;
    const double a = world.patch_area(p);
    num += a * got;
    den += a * expected;
    err += a * (got - expected) * (got - expected);
    err_mean += a * (got - kd * kSky) * (got - kd * kSky);  // what the texture's global mean predicts
  }
  EXPECT_NEAR(num / den, 1.0, 0.03);
  // The per-patch error is the solver's noise (rms 0.06 here), far below the error of the global
  // mean (the texture's spread, 0.26 in albedo, plus that noise).
  EXPECT_LT(std::sqrt(err / 4.0), 0.5 * std::sqrt(err_mean / 4.0));
}

// A floor (kd 0.5) under a black occluder 100 times wider than its height above the floor, cut
// out by an alpha mask where x > 0 (coverage 1 for u < 1/2, 0 beyond, cutoff 0.5). Every floor
// point x sees the sky through the half-plane x > 0 of the occluder, and points x and -x together
// see a whole hemisphere: the floor's mean irradiance is half the sky's.
Scene floor_under_half_masked_occluder() {
  Scene s;
  s.name = "half_masked";
  Material floor;
  floor.name = "floor";
  floor.kd = Rgb(0.5f);
  Material occluder;
  occluder.name = "occluder";
  occluder.kd = Rgb(0.0f);
  occluder.alpha_map.id = add_texture(s, "alpha", 2, 1, 4, {0, 0, 0, 1, 0, 0, 0, 0});
  occluder.alpha_map.wrap_u = occluder.alpha_map.wrap_v = Wrap::clamp;
  occluder.alpha_mode = AlphaMode::mask;
  occluder.alpha_cutoff = 0.5f;
  s.materials = {floor, occluder};
  add_plane(s, 1.0f, 0.0f, 0);
  add_plane(s, 100.0f, 0.02f, 1);
  s.sky = Rgb{kSky};
  return s;
}

TEST(AlphaMask, RaysPassExactlyThroughTheMaskedPart) {
  World world(floor_under_half_masked_occluder());
  ASSERT_TRUE(world.textures().any_cut_out());
  Rng rng(1, 0);
  int wrong = 0, n = 2000;
  for (int i = 0; i < n; ++i) {
    const float x = (rng.uniform() - 0.5f) * 1.8f, z = (rng.uniform() - 0.5f) * 1.8f;
    if (std::abs(x) < 1e-3f) continue;
    Ray ray;
    ray.org = {x, 1.0f, z};
    ray.dir = {0, -1, 0};
    Hit hit;
    ASSERT_TRUE(world.caster().intersect(ray, hit));
    const bool on_occluder = world.material(hit.prim).name == "occluder";
    wrong += on_occluder != (x < 0);
    // Occlusion agrees: a ray ending just above the floor is blocked only where x < 0.
    ray.tfar = 0.99f;
    wrong += world.caster().occluded(ray) != (x < 0);
  }
  EXPECT_EQ(wrong, 0);
}

TEST(AlphaMask, HalfMaskedOccluderLetsHalfTheSkyThrough) {
  World world(floor_under_half_masked_occluder());
  // Path tracer at the floor's centre: the half-plane x > 0 is open, so rho L / 2.
  PathTracerOptions pt;
  pt.film.threads = 1;
  const PathTracer tracer(world, pt);
  EXPECT_NEAR(traced_at(world, tracer, {0.0f, 0, 0.2f}, 4000, 4).g, 0.25f * kSky, 0.015f);
  // Solver: the floor's front side, by area, receives half the sky (0 if the mask were ignored).
  SolverOptions so;
  so.rays = 300000;
  so.seed = 2;
  const RadianceState state = solve(world, so);
  double sum = 0, area = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (world.material(p).name != "floor") continue;
    sum += world.patch_area(p) * state.main_radiance(side_index(p, true)).g;
    area += world.patch_area(p);
  }
  EXPECT_NEAR(sum / area, 0.25 * kSky, 0.0125);
}

// A lamp over a floor: the quad y = 1, |x|, |z| <= 1, emitting downward (kd 0), its emission
// texture two texels along u = (x + 1) / 2 of 0 and 1 (clamped: Le(u) = 0 for u <= 1/4, a linear
// ramp to 1 at u = 3/4, 1 beyond), Le = the texture's mean (1/2) as the loaders set it; the
// floor y = 0, |x|, |z| <= 3, kd 0.5. Nothing else: the floor's light is the lamp's direct light.
Scene floor_under_textured_lamp() {
  Scene s;
  s.name = "textured_lamp";
  Material floor;
  floor.name = "floor";
  floor.kd = Rgb(0.5f);
  Material lamp;
  lamp.name = "lamp";
  lamp.kd = Rgb(0.0f);
  lamp.Le_map.id = add_texture(s, "ramp", 2, 1, 3, {0, 0, 0, 1, 1, 1});
  lamp.Le_map.wrap_u = lamp.Le_map.wrap_v = Wrap::clamp;
  lamp.Le = s.textures[lamp.Le_map.id].mean().rgb;
  s.materials = {floor, lamp};
  add_plane(s, 3.0f, 0.0f, 0);
  const auto base = static_cast<uint32_t>(s.mesh.positions.size());
  s.mesh.positions.insert(s.mesh.positions.end(), {{-1, 1, -1}, {1, 1, -1}, {1, 1, 1}, {-1, 1, 1}});
  s.mesh.uvs.insert(s.mesh.uvs.end(), {{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  s.mesh.triangles.push_back({base, base + 1, base + 2});  // winding normal -y: emits downward
  s.mesh.triangles.push_back({base, base + 2, base + 3});
  s.mesh.material_ids.insert(s.mesh.material_ids.end(), {1u, 1u});
  return s;
}

// The floor's outgoing radiance at (x, 0, z) by direct integration over the lamp (a 400 x 400
// midpoint grid): rho / pi * int Le(y) cos_x cos_y / r^2 dA, with cos_x = cos_y = 1 / r.
double integrated_floor_radiance(const Texture& ramp, float x, float z) {
  const int n = 400;
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double lx = -1 + 2 * (i + 0.5) / n, lz = -1 + 2 * (j + 0.5) / n;
      const double Le = ramp.sample({float((lx + 1) / 2), float((lz + 1) / 2)}, 0, Wrap::clamp, Wrap::clamp).rgb.g;
      const double r2 = (lx - x) * (lx - x) + 1 + (lz - z) * (lz - z);
      sum += Le / (r2 * r2);
    }
  return 0.5 / kPi * sum * (4.0 / (n * n));
}

TEST(EmissionTexture, LampLightsTheFloorAsItsTexelsSay) {
  const Scene scene = floor_under_textured_lamp();
  const Texture ramp = scene.textures[0];
  World world(scene);
  ASSERT_TRUE(world.textures().emission_textured());
  PathTracerOptions pt;
  pt.film.threads = 1;
  const PathTracer tracer(world, pt);
  // Under the dark end, the middle and the bright end: 0.0268, 0.0719, 0.1170 (the untextured
  // lamp of the same power would give 0.0719 at both ends). Relative sigma per path ~0.5.
  for (float x : {-0.8f, 0.0f, 0.8f}) {
    const double expected = integrated_floor_radiance(ramp, x, 0.1f);
    EXPECT_NEAR(traced_at(world, tracer, {x, 0, 0.1f}, 8000, uint64_t(7 + 10 * x)).g, expected, 0.03 * expected + 0.001)
        << "x = " << x;
  }
  // Each lamp patch emits the texture's mean over it (a brute-force average of the texel).
  Rng rng(5, 0);
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (world.material(p).name != "lamp") continue;
    const PatchGeometry g = world.patch(p);
    double sum = 0;
    for (int i = 0; i < 2000; ++i) {
      float s = rng.uniform(), t = rng.uniform();
      if (s + t > 1) s = 1 - s, t = 1 - t;
      const Vec3 y = g.point(s, t);
      sum += ramp.sample({(y.x + 1) / 2, (y.z + 1) / 2}, 0, Wrap::clamp, Wrap::clamp).rgb.g;
    }
    EXPECT_NEAR(world.own_emission(p, true).g, sum / 2000, 0.01);
  }
}

TEST(EmissionTexture, SolverAndImagePassSeeTheTexturedLamp) {
  WorldOptions wo;
  wo.tessellation.target_patches = 4000;  // floor patches about 0.14 m across
  World world(floor_under_textured_lamp(), wo);
  SolverOptions so;
  so.rays = 1000000;
  so.seed = 4;
  const RadianceState state = solve(world, so);
  // The solver's floor under the dark and the bright end (patches within 0.2 of x = -0.8 / 0.8).
  for (float x : {-0.8f, 0.8f}) {
    double sum = 0, area = 0;
    for (size_t p = 0; p < world.patch_count(); ++p) {
      if (world.material(p).name != "floor") continue;
      const PatchGeometry g = world.patch(p);
      const Vec3 c = g.point(1.0f / 3, 1.0f / 3);
      if (std::abs(c.x - x) > 0.2f || std::abs(c.z) > 0.2f) continue;
      sum += world.patch_area(p) * state.main_radiance(side_index(p, true)).g;
      area += world.patch_area(p);
    }
    ASSERT_GT(area, 0);
    const double expected = integrated_floor_radiance(world.scene().textures[0], x, 0);
    EXPECT_NEAR(sum / area, expected, 0.08 * expected) << "x = " << x;
  }
  // The camera looking up at the lamp from the floor sees its texture: the pixels near u = 1
  // are the texel 1 (Le 0.5 times tint 2), those near u = 0 black.
  Camera camera;
  camera.eye = {0, 0.01f, 0};
  camera.target = {0, 1, 0};
  camera.up = {0, 0, 1};
  camera.fov_y_deg = 60;
  camera.width = camera.height = 16;
  ImagePassOptions po;
  po.spp = 4;
  po.threads = 1;
  const test::PassRun run = test::solve_and_compose(world, camera, so, po, 6);
  Rgbd a, b;
  for (int y = 6; y < 10; ++y) {
    a += run.image.at(0, y);
    b += run.image.at(15, y);
  }
  const double lo = std::min(a.g, b.g) / 4, hi = std::max(a.g, b.g) / 4;
  EXPECT_LT(lo, 0.01);
  EXPECT_NEAR(hi, 1.0, 0.02);
}

}  // namespace
}  // namespace metrolux
