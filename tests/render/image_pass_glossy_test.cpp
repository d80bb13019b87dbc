// The smooth image pass's (--no-gather) glossy indirect term (docs/DESIGN.md §8.3): the representative
// snapshots drawn over the iterations with probability proportional to their steps (a
// chi-square test), the image per pixel against the snapshots' analytic shapes (not per patch),
// and the single-bounce scene where the indirect part must vanish.
#include "metrolux/render/image_pass.h"
#include "metrolux/scene/builtin.h"

#include "image_pass_test_util.h"
#include "render_test_scenes.h"

#include <gtest/gtest.h>

#include <array>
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
    const size_t side = side_index(p, true);
    state.glossy(side).rep_ind = {Rgb{1.0f, 0.8f, 0.6f}, normalize(w_world), 1.0f};
    state.set_C(side, state.C(side, false), C_ind);
  }
}

// Hand-made state: two post-burn-in iterations (100 and 300 steps) with different indirect
// representatives, and one burn-in iteration with a third that must be ignored. Each of the 16
// slots holds one of the two; per pixel the glossy term must be C_ind * (n_1 shape_1 + n_2
// shape_2) / 16 (n_k the slots holding iteration k) evaluated toward the eye of that pixel: the
// pixel's 16 camera samples take the 16 slots once each. Checked against the average over a
// 12x12 grid of eye rays in the pixel (the difference is the integration error of a smooth lobe
// over 16 samples that each take one slot's shape, measured 1.2% of the peak). The term varies across a patch; the
// per-patch variant does not.
TEST(ImagePassGlossy, EvaluatesTheSnapshotsPerPixel) {
  const World world = glossy_floor_world();
  const Camera cam = floor_camera(32, 24);
  ImagePassOptions po;
  po.gather = false;  // the smooth mode's snapshots
  po.spp = 16;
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
  const float C_final = 0.25f;  // C_ind of the final state scales the snapshot's shape
  for (size_t p = 0; p < world.patch_count(); ++p)
    if (world.material(p).is_glossy()) {
      const size_t side = side_index(p, true);
      state.set_C(side, state.C(side, false), C_final);
    }
  ImagePassStats st;
  const Image g = pass.glossy_image(state, &st);
  const Image gp = per_patch.glossy_image(state);
  EXPECT_EQ(st.glossy_steps, 400);
  EXPECT_EQ(st.glossy_iterations, 2);
  EXPECT_FALSE(st.glossy_fallback);
  int n1 = 0, n2 = 0;
  for (int j = 0; j < po.glossy_spp; ++j) {
    const int k = pass.glossy_slot_iteration(j);
    n1 += k == 0;
    n2 += k == 1;
  }
  EXPECT_EQ(n1 + n2, po.glossy_spp) << "every slot holds a post-burn-in iteration";
  std::printf("slots: %d of iteration 1 (100 steps), %d of iteration 2 (300 steps)\n", n1, n2);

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
          Rgb v =
              (s1.indirect_glossy_shape(s, -ray.dir) * float(n1) + s2.indirect_glossy_shape(s, -ray.dir) * float(n2)) *
              (C_final / float(po.glossy_spp));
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
  std::printf("glossy snapshots: %d pixels, peak %.4f, max |error| %.5f (%.3f%% of peak)\n", checked, peak, max_err,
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

// The snapshots are weighted reservoirs: after post-burn-in iterations of 100, 300 and 600 steps
// a slot holds each with probability 0.1, 0.3, 0.6 (whatever the order of the iterations),
// independently of the other slots: 16 slots x 400 seeds against those frequencies by
// chi-square (2 degrees of freedom, 13.8 is p = 0.001). A sampler that kept the last iteration
// (or the first) fails by orders of magnitude.
TEST(ImagePassGlossy, SnapshotSlotsHoldEachIterationWithProbabilityProportionalToItsSteps) {
  const World world = glossy_floor_world();
  const Camera cam = floor_camera(8, 6);
  RadianceState state(world);
  set_floor_representative(state, world, {0.0f, 0.8f, 0.6f}, 1.0f);
  const long long steps[3] = {100, 300, 600};
  for (const std::array<int, 3> order : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{2, 1, 0}}) {
    long long count[3] = {0, 0, 0};
    long long total = 0;
    for (uint64_t seed = 1; seed <= 400; ++seed) {
      ImagePassOptions po;
      po.gather = false;
      po.glossy_spp = 16;
      po.seed = seed;
      ImagePass pass(world, cam, po);
      IterationStats is;
      for (int k : order) {
        is.steps = steps[k];
        pass.on_iteration(state, is);
      }
      for (int j = 0; j < po.glossy_spp; ++j) {
        const int it = pass.glossy_slot_iteration(j);
        ASSERT_GE(it, 0);
        ++count[order[static_cast<size_t>(it)]];
        ++total;
      }
    }
    double chi2 = 0;
    for (int k = 0; k < 3; ++k) {
      const double expected = double(total) * double(steps[k]) / 1000.0;
      chi2 += (double(count[k]) - expected) * (double(count[k]) - expected) / expected;
    }
    std::printf("slot frequencies %.4f %.4f %.4f (expected 0.1 0.3 0.6), chi2 %.2f\n", double(count[0]) / total,
                double(count[1]) / total, double(count[2]) / total, chi2);
    EXPECT_LT(chi2, 13.8);
  }
}

// Snapshots are kept only for the glossy sides the camera can see: the eye on the side's
// half-space and the triangle not wholly outside the view pyramid. On `room` (its glossy floor
// runs behind and beside the camera) every glossy side a primary ray hits, over a dense grid of
// film positions reaching 1 pixel beyond the image (the tent filter's reach), keeps them, while
// the floor behind the camera and every back side are left out.
TEST(ImagePassGlossy, SnapshotsOnlyForGlossySidesTheCameraCanSee) {
  const World world(make_builtin_scene("room"));
  Camera cam = world.scene().camera;
  cam.width = 40;
  cam.height = 30;
  ImagePassOptions po;
  po.gather = false;
  po.filter = PixelFilter::tent;
  ImagePass pass(world, cam, po);
  size_t glossy_sides = 0, kept = 0;
  for (size_t p = 0; p < world.patch_count(); ++p)
    if (world.material(p).is_glossy())
      for (bool front : {true, false}) {
        ++glossy_sides;
        kept += pass.has_glossy_snapshots(side_index(p, front)) ? 1 : 0;
      }
  EXPECT_EQ(pass.glossy_sample_count(), kept * static_cast<size_t>(po.glossy_spp));
  const CameraRays rays = cam.rays();
  size_t glossy_hits = 0;
  const int n = 8;  // film positions per pixel and axis
  for (int j = -n; j <= (cam.height + 1) * n; ++j)
    for (int i = -n; i <= (cam.width + 1) * n; ++i) {
      const Ray ray{rays.eye, rays.direction(static_cast<float>(i) / n, static_cast<float>(j) / n)};
      Hit hit;
      if (!world.caster().intersect(ray, hit) || !world.material(hit.prim).is_glossy()) continue;
      ++glossy_hits;
      ASSERT_TRUE(pass.has_glossy_snapshots(side_index(hit.prim, hit.front)))
          << "film position (" << float(i) / n << ", " << float(j) / n << ") sees patch " << hit.prim;
    }
  std::printf("room: %zu of %zu glossy sides keep snapshots; %zu glossy hits checked\n", kept, glossy_sides,
              glossy_hits);
  EXPECT_GT(glossy_hits, 1000u);
  EXPECT_LT(kept, glossy_sides / 2) << "back sides and the floor out of view are left out";
}

// Before any post-burn-in iteration the glossy term falls back to the state's current
// representative (progressive images early in the solve).
TEST(ImagePassGlossy, FallsBackToTheCurrentRepresentativeBeforeAnyIteration) {
  const World world = glossy_floor_world();
  const Camera cam = floor_camera(16, 12);
  ImagePassOptions po;
  po.gather = false;  // the smooth mode's snapshots
  po.spp = 1;
  po.glossy_spp = 4;
  ImagePass pass(world, cam, po);
  RadianceState state(world);
  set_floor_representative(state, world, {0.0f, 0.8f, 0.6f}, 0.5f);
  // Enough main part that the capped representative (RadianceState::glossy_weight) is not 0.
  for (size_t s = 0; s < state.side_count(); ++s) state.set_side(s, SideState{state.side(s).Ld, Rgb{1.0f}});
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
    EXPECT_EQ(state.C(s, true), 0.0f);
    ld_total += luminance(state.side(s).Ld);
  }
  EXPECT_GT(ld_total, 0.0);
  for (const Rgb& p : pass.diffuse_indirect_image(state).pixels) ASSERT_EQ(luminance(p), 0.0f);

  const FilmResult ref = test::path_reference(world, cam, 64, 8);
  double var_pt = 0;
  for (const Rgb& v : ref.variance_of_mean.pixels)
    var_pt += 0.2126 * 0.2126 * v.r + 0.7152 * 0.7152 * v.g + 0.0722 * 0.0722 * v.b;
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
