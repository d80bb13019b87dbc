// Never negative (render/image_pass.h, solver/radiance_state.h glossy_weight): no stored
// radiance, no pixel of either image-pass mode, no preview value is negative or non-finite, on
// every scene in data/scenes that has an emitter; and on a glossy scene the arrangements
// that keep them so do not move the mean: the gather's mean equals the path tracer's
// (image_pass_gather_test.cpp), the smooth mode's clamp moves it by less than its noise.
#include "metrolux/render/image_pass.h"

#include "image_pass_test_util.h"
#include "support/test_paths.h"

#include "metrolux/render/patch_view.h"
#include "metrolux/scene/load.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace metrolux {
namespace {

struct NegativeCount {
  long long negative = 0, nonfinite = 0;
  float min = 0;
};

NegativeCount count(const Image& img) {
  NegativeCount c;
  for (const Rgb& p : img.pixels)
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(p[k]))
        ++c.nonfinite;
      else if (p[k] < 0)
        ++c.negative;
      if (std::isfinite(p[k])) c.min = std::min(c.min, p[k]);
    }
  return c;
}

bool has_emitter(const Scene& s) {
  for (uint32_t m : s.mesh.material_ids)
    if (s.materials[m].is_emissive()) return true;
  return false;
}

std::vector<std::string> shared_scene_files() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(test::scenes_dir())) {
    if (!e.is_regular_file()) continue;
    const std::string p = e.path().string(), ext = e.path().extension().string();
    if (ext == ".obj" || ext == ".ply" || ext == ".gltf" || ext == ".glb" ||
        (ext == ".json" && e.path().filename() == "scene.json"))
      out.push_back(p);
  }
  // The large optional staircase, where it is present (test::large_scenes_dir()).
  if (const std::string stair = test::large_scene_path("staircase_bitterli/scene.json"); std::filesystem::exists(stair))
    out.push_back(stair);
  std::sort(out.begin(), out.end());
  return out;
}

// Small renders of every shared scene with an emitter (the list: the mirror box had
// 23k negative pixels, the staircase a minimum of -51): the solver state (Ld, Ld_ind, C, C_ind
// and the difference term toward the eye), the gather, the smooth mode and the preview.
TEST(ImagePassNonNegative, NoNegativeValueOnAnySharedScene) {
  int rendered = 0;
  for (const std::string& file : shared_scene_files()) {
    Scene scene = load_scene(file);
    if (!has_emitter(scene)) continue;
    SCOPED_TRACE(file);
    const bool big = scene.mesh.triangle_count() > 100'000;
    World world(std::move(scene));
    const Camera cam = world.scene().has_camera ? test::with_size(world.scene().camera, 24, 24)
                                                : frame_camera(bounds_of(world.mesh()), 24, 24);
    SolverOptions so;
    so.rays = big ? 400'000 : 150'000;
    ImagePassOptions gather;
    gather.spp = 4;
    ImagePassOptions smooth = gather;
    smooth.gather = false;
    ImagePass smooth_pass(world, cam, smooth);
    SolverCallbacks cb;
    cb.on_iteration = smooth_pass.iteration_callback();
    const RadianceState state = solve(world, so, nullptr, cb);
    long long bad_state = 0;
    for (size_t s = 0; s < state.side_count(); ++s) {
      const SideState& st = state.side(s);
      for (int k = 0; k < 3; ++k)
        if (!(st.Ld[k] >= 0) || !(st.Ld_ind[k] >= 0) || !std::isfinite(st.Ld[k])) ++bad_state;
      if (!(state.C(s, false) >= 0) || !(state.C(s, true) >= 0)) ++bad_state;
      // Outgoing radiance toward the side's own normal and a grazing direction.
      const Vec3 n = state.side_normal(s);
      const Vec3 t = normalize(Frame(n).to_world(Vec3{0.9f, 0.0f, 0.1f}));
      for (Vec3 w : {n, t}) {
        const Rgb L = state.main_radiance(s) + state.difference_term(s, w, false);
        const Rgb Li = st.Ld_ind + state.difference_term(s, w, true);
        for (int k = 0; k < 3; ++k)
          if (!(L[k] >= -1e-6f * (1 + state.main_radiance(s)[k])) || !(Li[k] >= -1e-6f * (1 + st.Ld_ind[k])))
            ++bad_state;
      }
    }
    EXPECT_EQ(bad_state, 0) << "negative or non-finite stored radiance";
    const NegativeCount g = count(ImagePass(world, cam, gather).compose(state));
    const NegativeCount sm = count(smooth_pass.compose(state));
    const NegativeCount pv = count(render_patch_view(world, cam, state, vertex_radiance_of(state), PatchViewOptions{}));
    std::printf("%s: gather %lld negative (min %g), smooth %lld (min %g), preview %lld\n", file.c_str(), g.negative,
                g.min, sm.negative, sm.min, pv.negative);
    EXPECT_EQ(g.negative + g.nonfinite, 0);
    EXPECT_EQ(sm.negative + sm.nonfinite, 0);
    EXPECT_EQ(pv.negative + pv.nonfinite, 0);
    ++rendered;
  }
  EXPECT_GE(rendered, 10) << "the McGuire boxes and the tinyobjloader box (and the staircase where present)";
}

// The smooth mode clamps Ld_ind + glossy term at 0 per pixel. On McGuire's sphere box at its
// own triangles (where the raw sum goes negative: the representative's difference term
// over-subtracts on the mirror sphere) the clamp must move the image mean by less than the
// noise of that mean over independent seeds, and leave no negative pixel.
TEST(ImagePassNonNegative, SmoothClampKeepsTheMean) {
  World world(load_scene(test::scene_path("cornell_box_mcguire/CornellBox-Sphere.obj")));
  const Camera cam = frame_camera(bounds_of(world.mesh()), 48, 48);
  SolverOptions so;
  so.rays = 200'000;
  ImagePassOptions clamped;
  clamped.gather = false;
  clamped.spp = 4;
  ImagePassOptions raw = clamped;
  raw.clamp_negative = false;
  std::vector<double> means, diffs;
  long long raw_negative = 0, clamped_negative = 0;
  for (int k = 0; k < 4; ++k) {
    so.seed = clamped.seed = raw.seed = 40 + k;
    ImagePass a(world, cam, clamped), b(world, cam, raw);
    SolverCallbacks cb;
    cb.on_iteration = [&](const RadianceState& st, const IterationStats& is) {
      a.on_iteration(st, is);
      b.on_iteration(st, is);
    };
    const RadianceState state = solve(world, so, nullptr, cb);
    const Image ia = a.compose(state), ib = b.compose(state);
    clamped_negative += count(ia).negative;
    raw_negative += count(ib).negative;
    means.push_back(test::image_mean(ib));
    diffs.push_back(test::image_mean(ia) - test::image_mean(ib));
  }
  const auto [m, var] = test::mean_var(means);
  const auto [dm, dvar] = test::mean_var(diffs);
  std::printf(
      "smooth clamp: raw mean %.5f (sd over seeds %.5f), clamp adds %.6f; negative channels raw %lld, "
      "clamped %lld\n",
      m, std::sqrt(var), dm, raw_negative, clamped_negative);
  EXPECT_EQ(clamped_negative, 0);
  EXPECT_GE(dm, 0.0);
  EXPECT_LT(dm, std::sqrt(var)) << "the clamp must not move the mean beyond the seed-to-seed noise";
}

}  // namespace
}  // namespace metrolux
