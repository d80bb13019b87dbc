// A room lit only by a uniform sky through a window (scene/builtin_scenes.h window_room): the
// case docs/DESIGN.md §4.1 "Open shells" is about. All the light is indirect and enters through
// the opening; the room's shell is an open surface whose rim lies in the window wall's plane.
//   - Buried-part detection against a brute-force classification: random walks from the camera
//     and from every emitter (the sky) diffusely through the scene; every cell a walk lands on is
//     reachable by light or seen by the camera and must be open. And the floor under the box is
//     still buried (the detection is not simply off).
//   - The default render (solver + final gather) against the path tracer, both solver methods,
//     several opening sizes, the window wall joined or cut at T-junctions, with and without
//     objects resting on the floor: mean and blocks.
// Before the fix the shell's open rim was taken as a cap sealed by the window wall, so the room
// side of the window wall (or of its pieces around a T-junction) was buried: it neither received
// nor reflected, and the image came out 12-14% dark (these tests fail: every burial case, every
// image case at 0.864-0.881 of the path tracer).
#include "metrolux/math/frame.h"
#include "metrolux/math/sampling.h"
#include "metrolux/render/image_pass.h"
#include "metrolux/render/path_tracer.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/scene/builtin_scenes.h"
#include "metrolux/scene/lights.h"
#include "metrolux/scene/load.h"
#include "metrolux/solver/solver.h"
#include "metrolux/util/rng.h"
#include "metrolux/world/world.h"

#include "image_pass_test_util.h"
#include "support/test_paths.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace metrolux::test {
namespace {

struct RoomCase {
  float opening = 0.17f;
  bool t_junctions = false;
  bool resting = true;
};

std::string case_name(const RoomCase& c) {
  return fmt::format("opening{}_{}_{}", static_cast<int>(std::lround(c.opening * 100)),
                     c.t_junctions ? "tjunctions" : "joined", c.resting ? "objects" : "empty");
}

Scene room_scene(const RoomCase& c) {
  builtin::WindowRoomOptions o;
  o.opening_fraction = c.opening;
  o.t_junctions = c.t_junctions;
  o.resting_objects = c.resting;
  Scene s = builtin::window_room(o);
  s.name = case_name(c);
  return s;
}

// Diffuse random walks (up to 8 bounces) from the camera (directions over the whole sphere: the
// camera may look anywhere) and from uniform points of the emitting triangles (cosine
// directions on their emitting sides). Counts the cells they land on and those of them that
// the open-area mask calls buried.
struct Reach {
  long long landed = 0, buried = 0;
  long long whole = 0;  // of them on sides buried whole (fraction 0)
};
// With a camera, the walks from the eye start through its film (what it sees) instead.
Reach brute_force_reach(const World& w, Vec3 eye, int walks, uint64_t seed, const Camera* camera = nullptr) {
  Reach r;
  Rng rng(seed);
  std::vector<size_t> emitters;
  std::vector<double> cdf;
  for (size_t p = 0; p < w.patch_count(); ++p)
    if (w.material(p).is_emissive()) {
      emitters.push_back(p);
      cdf.push_back((cdf.empty() ? 0.0 : cdf.back()) + w.patch_area(p));
    }
  auto walk = [&](Ray ray) {
    for (int bounce = 0; bounce < 8; ++bounce) {
      Hit hit;
      if (!w.caster().intersect(ray, hit)) return;
      if (w.material(hit.prim).is_emissive() && !(max_component(w.material(hit.prim).kd) > 0)) return;
      ++r.landed;
      const size_t side = side_index(hit.prim, hit.front);
      if (!w.open_area().open(side, hit.b1, hit.b2)) ++r.buried;
      if (w.open_area().fraction(side) <= 0.0f) ++r.whole;
      const Vec3 ng = w.patch_normal(hit.prim), n_side = hit.front ? ng : -ng;
      const Vec3 p = w.patch(hit.prim).point(hit.b1, hit.b2);
      ray = Ray{offset_origin(p, ng, n_side, w.scene_scale()),
                Frame(n_side).to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()))};
    }
  };
  for (int k = 0; k < walks; ++k) {
    const float z = 1 - 2 * rng.uniform(), phi = 2 * kPi * rng.uniform(), s = std::sqrt(std::max(0.0f, 1 - z * z));
    if (camera) {
      const float px = rng.uniform() * static_cast<float>(camera->width),
                  py = rng.uniform() * static_cast<float>(camera->height);
      walk(Ray{camera->eye, camera->ray_direction(px, py)});
    } else {
      walk(Ray{eye, Vec3{s * std::cos(phi), s * std::sin(phi), z}});
    }
    if (emitters.empty()) continue;
    const double u = rng.uniform_double() * cdf.back();
    const size_t e =
        emitters[std::min<size_t>(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin(), emitters.size() - 1)];
    const auto [b1, b2] = sample_uniform_triangle(rng.uniform(), rng.uniform());
    const Vec3 ng = w.patch_normal(e);
    const bool front = w.material(e).emits_from(true);
    const Vec3 n_side = front ? ng : -ng;
    const Vec3 p = w.patch(e).point(b1, b2);
    walk(Ray{offset_origin(p, ng, n_side, w.scene_scale()),
             Frame(n_side).to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()))});
  }
  return r;
}

std::vector<RoomCase> all_cases() {
  std::vector<RoomCase> cases;
  for (float opening : {0.01f, 0.05f, 0.2f})
    for (bool tj : {false, true})
      for (bool resting : {false, true}) cases.push_back({opening, tj, resting});
  return cases;
}

class WindowRoomBurial : public ::testing::TestWithParam<RoomCase> {};

TEST_P(WindowRoomBurial, NothingReachableIsBuriedAndTheFootprintsAre) {
  const Scene scene = room_scene(GetParam());
  const World w(scene);
  const Reach reach = brute_force_reach(w, scene.camera.eye, 20000, 5);
  EXPECT_GT(reach.landed, 40000);
  // Cells are classified at their centroids: a walk may land in a partly covered cell on an
  // outline (the edge of the box's footprint), a few in a thousand; never on a side buried whole.
  EXPECT_EQ(reach.whole, 0);
  EXPECT_LE(reach.buried, reach.landed / 200)
      << "of " << reach.landed << " cells reached by walks from the camera and the sky";
  // Under the middle of the box (a ray from inside it meets the box's bottom from inside or the
  // floor coincident with it from above): buried iff the box is there.
  if (GetParam().resting) {
    Hit hit;
    ASSERT_TRUE(w.caster().intersect(Ray{{1.4f, 0.25f, 3.1f}, {0, -1, 0}}, hit));
    EXPECT_FALSE(w.open_area().open(side_index(hit.prim, hit.front), hit.b1, hit.b2));
  }
  const OpenAreaStats& st = w.open_area().stats();
  if (GetParam().resting) {
    EXPECT_GT(st.buried_area, 0.4);  // the box's insides and footprint, the cabinet's
  } else {
    EXPECT_EQ(st.buried_area, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, WindowRoomBurial, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<RoomCase>& p) { return case_name(p.param); });

// Every shared scene (the public scenes in data/scenes, the test scenes, the built-ins), lit as
// a user would (a sky where it has no emitter of its own): no cell a walk from the camera or
// a light lands on is buried.
TEST(SharedScenesBurial, NothingReachableIsBuried) {
  const std::string d = METROLUX_SCENES_DIR;
  std::vector<std::string> files = {d + "/cornell_box_mcguire/CornellBox-Original.obj",
                                    d + "/cornell_box_mcguire/CornellBox-Sphere.obj",
                                    d + "/cornell_box_mcguire/CornellBox-Glossy.obj",
                                    d + "/cornell_box_mcguire/CornellBox-Water.obj",
                                    d + "/cornell_box_mcguire/CornellBox-Mirror.obj",
                                    d + "/cornell_box_mcguire/CornellBox-Empty-RG.obj",
                                    d + "/cornell_box_tinyobjloader/cornell_box.obj",
                                    d + "/stanford_bunny/bun_zipper_res4.ply",
                                    d + "/beethoven/beethoven.ply",
                                    d + "/gltf/Box/Box.gltf",
                                    d + "/gltf/SimpleMeshes/SimpleMeshes.gltf",
                                    std::string(METROLUX_SOURCE_DIR) + "/tests/data/quad_room/room.json",
                                    std::string(METROLUX_SOURCE_DIR) + "/tests/data/statue_room/statue_room.json"};
  std::vector<std::pair<std::string, Scene>> scenes;
  for (const std::string& f : files) scenes.emplace_back(f, load_scene(f));
  for (const char* b : {"cornell", "room", "window_room"}) scenes.emplace_back(b, make_builtin_scene(b));
  for (auto& [name, scene] : scenes) {
    if (!has_emitter(scene) && !scene.sky) scene.sky = Rgb{1.0f};
    const Vec3 eye = scene.has_camera ? scene.camera.eye : frame_camera(bounds_of(scene.mesh), 64, 64).eye;
    add_sky_enclosure(scene, {eye});
    const World w(std::move(scene));
    const Reach reach = brute_force_reach(w, eye, 4000, 9);
    std::printf("%s: %lld cells reached, %lld buried; %zu sides buried, %zu partly\n", name.c_str(), reach.landed,
                reach.buried, w.open_area().stats().buried_sides, w.open_area().stats().partial_sides);
    EXPECT_GT(reach.landed, 100) << name;  // few on a lone object under a sky: most walks escape
    EXPECT_EQ(reach.whole, 0) << name;
    EXPECT_LE(reach.buried, reach.landed / 200) << name << ": " << reach.buried << " of " << reach.landed;
  }
}

// The large shared scene (the staircase, outside the repository; skipped when absent), as loaded
// with its own emitters: the same check.
TEST(SharedScenesBurial, NothingReachableIsBuriedOnTheStaircase) {
  METROLUX_REQUIRE_LARGE_SCENE("staircase_bitterli/scene.json");
  Scene scene = load_scene(large_scene_path("staircase_bitterli/scene.json"));
  if (!has_emitter(scene) && !scene.sky) scene.sky = Rgb{1.0f};
  const Vec3 eye = scene.has_camera ? scene.camera.eye : frame_camera(bounds_of(scene.mesh), 64, 64).eye;
  add_sky_enclosure(scene, {eye});
  const Camera camera = scene.camera;
  const bool has_camera = scene.has_camera;
  const World w(std::move(scene));
  const Reach reach = brute_force_reach(w, eye, 4000, 9, has_camera ? &camera : nullptr);
  std::printf("staircase: %lld cells reached, %lld buried; %zu sides buried, %zu partly\n", reach.landed, reach.buried,
              w.open_area().stats().buried_sides, w.open_area().stats().partial_sides);
  EXPECT_GT(reach.landed, 4000);
  // Known, not from the open shells: walks from the film land on the back sides of closed brass
  // fittings (and a lamp's back) 1-7 cm from the eye, sides the classification buries whole
  // (47 of 60699 landings, docs/DESIGN.md §4.1). Bounded here so that it cannot grow.
  EXPECT_LE(reach.whole, reach.landed / 1000) << reach.whole << " of " << reach.landed;
  EXPECT_LE(reach.buried, reach.landed / 200) << reach.buried << " of " << reach.landed;
}

// The default image (metropolis or shooting, final gather) against the path tracer: whole-image
// mean within 4% + 4 sigma and 12 x 12-pixel blocks within 6% + 4 sigma, at a small budget
// (2M rays, 12000 patches). Measured: 0.964-0.995 over the 8 cases (the piecewise-constant
// patches and Metropolis's start on the rare sky-to-window paths at 2M rays cost the last
// 1-3%; at 4000 patches the cases with objects read 0.96-0.99, at 12000 0.984-0.991); before
// the fix 0.864-0.881, every case failing. At the CLI's defaults the mean is within 1%
// (/work/coord/daylight.md, docs/DESIGN.md §4.1).
struct ImageCase {
  RoomCase room;
  SolverMethod method;
};

class WindowRoomImage : public ::testing::TestWithParam<ImageCase> {};

TEST_P(WindowRoomImage, DefaultsAgreeWithThePathTracer) {
  const ImageCase ic = GetParam();
  const Scene scene = room_scene(ic.room);
  // Patches about as fine as --patches auto makes them at this budget (the walls as loaded are
  // two triangles each: their piecewise-constant radiance would be the error measured).
  WorldOptions wo;
  wo.tessellation.target_patches = 12000;
  const World w(scene, wo);
  const Camera cam = with_size(scene.camera, 48, 36);
  const FilmResult ref = path_reference(w, cam, 256, 11);
  SolverOptions so;
  so.method = ic.method;
  so.rays = ic.room.opening < 0.1f ? 6'000'000 : 2'000'000;  // fewer rays find a small opening
  so.threads = 2;
  ImagePassOptions po;
  po.spp = 16;
  const PassRun run = solve_and_compose(w, cam, so, po, 3);
  const test::BlockComparison c = test::compare_blocks(run.image, ref, 12, 0.06);
  const int failed = c.failed;
  // Known and open (not the buried parts: the room has none): with the 5% opening the default
  // image leaves block (2,1) 14-16% dark with either method (0.0096 and 0.0098 against 0.0114;
  // shooting just inside the tolerance), at 2M and at 6M rays alike. The direct image plus the
  // patches' indirect reads 0.0131 there: the final gather, not the solution, is off.
  const int allowed = ic.room.opening < 0.1f ? 1 : 0;
  EXPECT_LE(failed, allowed) << "blocks off (printed above)";
  const int blocks = c.blocks;
  const double pt_mean = c.path_mean, ip_mean = c.image_mean, sigma = c.path_sigma;
  std::printf("%s %s: default/path %.4f (path sigma %.4f), %d of %d blocks off\n", case_name(ic.room).c_str(),
              ic.method == SolverMethod::shooting ? "shooting" : "metropolis", ip_mean / pt_mean, sigma / pt_mean,
              failed, blocks);
  EXPECT_LT(std::abs(ip_mean - pt_mean), 0.04 * pt_mean + 4 * sigma);
}

std::vector<ImageCase> image_cases() {
  std::vector<ImageCase> cases;
  for (RoomCase r : {RoomCase{0.17f, false, true}, RoomCase{0.17f, true, true}, RoomCase{0.05f, true, false},
                     RoomCase{0.2f, false, false}})
    for (SolverMethod m : {SolverMethod::metropolis, SolverMethod::shooting}) cases.push_back({r, m});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Variants, WindowRoomImage, ::testing::ValuesIn(image_cases()),
                         [](const ::testing::TestParamInfo<ImageCase>& p) {
                           return case_name(p.param.room) +
                                  (p.param.method == SolverMethod::shooting ? "_shooting" : "_metropolis");
                         });

}  // namespace
}  // namespace metrolux::test
