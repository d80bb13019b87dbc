// The smooth image pass's (--no-gather) glossy indirect term (docs/DESIGN.md §8): the G-buffer accumulation over
// iterations against the analytic step-weighted average, evaluated per pixel (not per patch),
// and the single-bounce scene where the indirect part must vanish.
#include "metrolux/render/image_pass.h"

#include "image_pass_test_util.h"
#include "render_test_scenes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace metrolux {
namespace {

// Glossy floor (two triangles over [-4,4]^2) under a square light; camera looking down at it.
World glossy_floor_world() {
  Material floor;
  floor.kd = Rgb{0.2f};
  floor.ks = Rgb{0.6f};
  floor.exponent = 10.0f;
  return World(test::floor_under_square_light(floor, Rgb{2.0f}, 1.0f, 3.0f));
}

Camera floor_camera(int w, int h) {
  Camera c;
  c.eye = {0.0f, -3.0f, 2.0f};
  c.target = {0.0f, 0.5f, 0.0f};
  c.up = {0, 0, 1};
  c.fov_y_deg = 40;
  c.width = w;
  c.height = h;
  return c;
}

void set_floor_representative(RadianceState& state, const World& world, Vec3 w_world, float C_ind) {
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (!world.material(p).is_glossy()) continue;
    GlossySide& s = state.glossy(side_index(p, true));
    s.rep_ind = {Rgb{1.0f, 0.8f, 0.6f}, normalize(w_world), 1.0f};
    s.C_ind = C_ind;
  }
}

// Hand-made state: two post-burn-in iterations (100 and 300 steps) with different indirect
// representatives, and one burn-in iteration with a third that must be ignored. Per pixel the
// glossy term must be C_ind * (100 shape_1 + 300 shape_2) / 400 evaluated toward the eye of
// that pixel: checked against the average over a 12x12 grid of eye rays in the pixel (the pass
// uses 16 jittered samples; the difference is the integration error of a smooth lobe, measured
// below 0.5% of the peak). The term varies across a patch; the per-patch variant does not.
TEST(ImagePassGlossy, AccumulatesTheStepWeightedAverageOfTheRepresentativePerPixel) {
  const World world = glossy_floor_world();
  const Camera cam = floor_camera(32, 24);
  ImagePassOptions po;
  po.gather = false;  // the smooth mode's G-buffer
  po.spp = 1;
  po.glossy_spp = 16;
  ImagePass pass(world, cam, po);
  ImagePassOptions pp = po;
  pp.glossy_per_patch = true;
  ImagePass per_patch(world, cam, pp);
  ASSERT_GT(pass.glossy_sample_count(), 0u);

  RadianceState state(world);
  const Vec3 w1{0.0f, 0.8f, 0.6f}, w2{0.3f, 0.5f, 0.8f}, w_burn{0.9f, -0.2f, 0.3f};
  IterationStats is;
  is.burn_in = true;
  is.steps = 1000;
  set_floor_representative(state, world, w_burn, 5.0f);
  pass.on_iteration(state, is);
  per_patch.on_iteration(state, is);
  is.burn_in = false;
  is.steps = 100;
  set_floor_representative(state, world, w1, 5.0f);
  pass.on_iteration(state, is);
  per_patch.on_iteration(state, is);
  is.steps = 300;
  set_floor_representative(state, world, w2, 5.0f);
  pass.on_iteration(state, is);
  per_patch.on_iteration(state, is);
  const float C_final = 0.25f;  // C_ind of the final state scales the accumulated shape
  for (size_t p = 0; p < world.patch_count(); ++p)
    if (world.material(p).is_glossy()) state.glossy(side_index(p, true)).C_ind = C_final;
  ImagePassStats st;
  const Image g = pass.glossy_image(state, &st);
  const Image gp = per_patch.glossy_image(state);
  EXPECT_EQ(st.glossy_steps, 400);
  EXPECT_EQ(st.glossy_iterations, 2);
  EXPECT_FALSE(st.glossy_fallback);

  // Expected per pixel, with the shapes of rep 1 and rep 2 (state currently holds rep 2).
  RadianceState s1(world), s2(world);
  set_floor_representative(s1, world, w1, 1.0f);
  set_floor_representative(s2, world, w2, 1.0f);
  const int n = 12;
  double peak = 0, max_err = 0;
  std::vector<std::vector<double>> per_patch_values(world.patch_count()), per_pixel_values(world.patch_count());
  int checked = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      Rgbd sum;
      bool whole = true;
      size_t patch = world.patch_count();
      for (int j = 0; j < n && whole; ++j)
        for (int i = 0; i < n && whole; ++i) {
          Ray ray{cam.eye, cam.ray_direction(x + (i + 0.5f) / n, y + (j + 0.5f) / n)};
          Hit hit;
          if (!world.caster().intersect(ray, hit) || !world.material(hit.prim).is_glossy() ||
              (patch != world.patch_count() && hit.prim != patch)) {
            whole = false;
            break;
          }
          patch = hit.prim;
          const size_t s = side_index(hit.prim, hit.front);
          Rgb v = (s1.indirect_glossy_shape(s, -ray.dir) * 100.0f + s2.indirect_glossy_shape(s, -ray.dir) * 300.0f) *
                  (C_final / 400.0f);
          sum += v;
        }
      if (!whole) continue;  // pixel not entirely on one glossy patch
      const Rgb expected = sum.to_rgb(1.0 / (n * n));
      const Rgb got = g.at(x, y);
      for (int c = 0; c < 3; ++c) {
        peak = std::max(peak, std::abs(double(expected[c])));
        max_err = std::max(max_err, std::abs(double(got[c] - expected[c])));
      }
      per_pixel_values[patch].push_back(luminance(got));
      per_patch_values[patch].push_back(luminance(gp.at(x, y)));
      ++checked;
    }
  ASSERT_GT(checked, 200);
  ASSERT_GT(peak, 0.0);
  std::printf("glossy accumulation: %d pixels, peak %.4f, max |error| %.5f (%.3f%% of peak)\n", checked, peak, max_err,
              100 * max_err / peak);
  EXPECT_LT(max_err, 0.02 * peak);

  // Within one patch: per pixel varies (no facets), per patch is constant (a facet).
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (per_pixel_values[p].size() < 50) continue;
    const auto [m, v] = test::mean_var(per_pixel_values[p]);
    const auto [mp, vp] = test::mean_var(per_patch_values[p]);
    std::printf("patch %zu: per-pixel mean %.4f std %.4f; per-patch mean %.4f std %.6f\n", p, m, std::sqrt(v), mp,
                std::sqrt(vp));
    EXPECT_GT(std::sqrt(v), 0.2 * std::abs(m)) << "glossy term should vary across patch " << p;
    EXPECT_LT(std::sqrt(vp), 1e-4 * std::abs(mp) + 1e-7) << "per-patch evaluation is one value per patch";
  }
}

// Before any post-burn-in iteration the glossy term falls back to the state's current
// representative (progressive images early in the solve).
TEST(ImagePassGlossy, FallsBackToTheCurrentRepresentativeBeforeAnyIteration) {
  const World world = glossy_floor_world();
  const Camera cam = floor_camera(16, 12);
  ImagePassOptions po;
  po.gather = false;  // the smooth mode's G-buffer
  po.spp = 1;
  po.glossy_spp = 4;
  ImagePass pass(world, cam, po);
  RadianceState state(world);
  set_floor_representative(state, world, {0.0f, 0.8f, 0.6f}, 0.5f);
  // Enough main part that the capped representative (RadianceState::glossy_weight) is not 0.
  for (size_t s = 0; s < state.side_count(); ++s) state.side(s).Ld_ind = Rgb{1.0f};
  ImagePassStats st;
  const Image g = pass.glossy_image(state, &st);
  EXPECT_TRUE(st.glossy_fallback);
  double sum_abs = 0;
  for (const Rgb& p : g.pixels) sum_abs += std::abs(luminance(p));
  EXPECT_GT(sum_abs, 0.0);
  // With glossy_spp = 0 there is no glossy term at all.
  po.glossy_spp = 0;
  ImagePass none(world, cam, po);
  EXPECT_EQ(none.glossy_sample_count(), 0u);
  for (const Rgb& p : none.glossy_image(state).pixels) EXPECT_EQ(luminance(p), 0.0f);
}

// Single bounce: light -> floor -> camera, the light is black (kd = 0) and nothing else
// exists, so all light reaching the floor comes straight from the emitter: Ld_ind must be 0 on
// every side and the diffuse indirect image black, while Ld (total) equals the floor's direct
// radiance. The image pass then equals the path tracer in the mean (4 sigma); the variant with
// Ld in place of Ld_ind adds the (patch-averaged) direct light again and must fail by > 20 sigma.
TEST(ImagePassGlossy, SingleBounceSceneHasNoIndirectLight) {
  const World world(test::floor_under_square_light(test::diffuse(Rgb{0.5f}), Rgb{2.0f}, 1.0f, 1.0f));
  const Camera cam = floor_camera(32, 24);
  SolverOptions so;
  so.rays = 200'000;
  ImagePassOptions po;
  po.gather = false;  // the smooth mode's Ld_ind
  po.spp = 16;
  ImagePassOptions wrong = po;
  wrong.diffuse_from_total_Ld = true;
  so.seed = po.seed = wrong.seed = 3;
  ImagePass pass(world, cam, po), wrong_pass(world, cam, wrong);
  const RadianceState state = solve(world, so);
  double ld_total = 0;
  for (size_t s = 0; s < state.side_count(); ++s) {
    EXPECT_EQ(luminance(state.side(s).Ld_ind), 0.0f) << "side " << s;
    EXPECT_EQ(state.glossy(s).C_ind, 0.0f);
    ld_total += luminance(state.side(s).Ld);
  }
  EXPECT_GT(ld_total, 0.0);
  for (const Rgb& p : pass.diffuse_indirect_image(state).pixels) ASSERT_EQ(luminance(p), 0.0f);

  const FilmResult ref = test::path_reference(world, cam, 64, 8);
  double var_pt = 0;
  for (const Rgb& v : ref.variance_of_mean.pixels) var_pt += 0.2126 * 0.2126 * v.r + 0.7152 * 0.7152 * v.g + 0.0722 * 0.0722 * v.b;
  const double npix = static_cast<double>(ref.image.pixels.size());
  // The image pass's mean: its direct film with per-pixel variance from a second seed.
  const Image ip = pass.compose(state);
  po.seed = 4;
  const Image ip2 = ImagePass(world, cam, po).compose(state);
  double var_ip = 0;
  for (size_t i = 0; i < ip.pixels.size(); ++i) {
    const double d = luminance(ip.pixels[i]) - luminance(ip2.pixels[i]);
    var_ip += d * d / 2;  // per-pixel variance from two independent estimates
  }
  const double sigma = std::sqrt(var_pt + var_ip) / npix;
  const double m_pt = test::image_mean(ref.image), m_ip = test::image_mean(ip);
  const double m_wrong = test::image_mean(wrong_pass.compose(state));
  std::printf("single bounce: PT %.5f IP %.5f (Ld variant %.5f), sigma %.6f\n", m_pt, m_ip, m_wrong, sigma);
  EXPECT_NEAR(m_ip, m_pt, 4 * sigma);
  EXPECT_GT(std::abs(m_wrong - m_pt), 20 * sigma);  // measured: ~35 sigma (Ld is flat per patch)
}

}  // namespace
}  // namespace metrolux
