// Contacts (world/open_area.h): buried regions under resting objects are found where they are
// and nowhere else (no visible point, no side of a thin panel, nothing in a furnace), and the
// solver's radiance of the sides around a contact agrees with the path tracer's mean over the
// same open parts, where without the buried regions it is 3-18% dark.
//
// Tolerances: the path tracer's standard error and the solver's seed-to-seed spread (two fixed
// seeds) give sigma; on top of 4 sigma, the discretisation error of piecewise-constant patches,
// measured with contacts at 0.3-3.5% on these groups (at 2000 patches and as loaded), is allowed
// up to 5%. Without contacts the same groups are off by 3-18% (contact room) and 3-12% (McGuire).
#include "metrolux/render/path_tracer.h"
#include "metrolux/scene/load.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/solver/reference_radiosity.h"
#include "metrolux/solver/solver.h"

#include "contact_scenes.h"
#include "image_pass_test_util.h"
#include "support/test_paths.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <filesystem>

namespace metrolux::test {
namespace {

World contact_world(bool contacts, long long patches = 0) {
  WorldOptions wo;
  wo.contacts.enabled = contacts;
  wo.tessellation.target_patches = patches;
  return World(contact_room(), wo);
}

struct Group {
  const char* name;
  std::function<bool(const World&, size_t patch, bool front)> member;
};

// Open-area-weighted mean of Le + Ld over the sides of a group, and of the path-traced
// reference over the same open parts.
struct GroupError {
  double solver = 0, reference = 0, reference_se = 0;
  double relative() const { return (solver - reference) / reference; }
};

Vec3 centroid(const World& w, size_t p) { return w.patch(p).point(1.0f / 3, 1.0f / 3); }
bool near_rect(float a, float b, float a0, float a1, float b0, float b1, float d) {
  return a > a0 - d && a < a1 + d && b > b0 - d && b < b1 + d;
}

std::vector<Group> contact_room_groups() {
  return {
      {"floor around A",
       [](const World& w, size_t p, bool f) {
         const Vec3 c = centroid(w, p);
         return f && w.material_id(p) == 0 && w.patch(p).normal.y > 0.9f &&
                near_rect(c.x, c.z, -0.7f, -0.1f, 0, 0.6f, 0.25f);
       }},
      {"floor around B",
       [](const World& w, size_t p, bool f) {
         const Vec3 c = centroid(w, p);
         return f && w.material_id(p) == 0 && w.patch(p).normal.y > 0.9f &&
                near_rect(c.x, c.z, 0.1f, 0.7f, -1, -0.5f, 0.25f);
       }},
      {"wall around B",
       [](const World& w, size_t p, bool f) {
         const Vec3 c = centroid(w, p);
         return f && w.material_id(p) == 0 && w.patch(p).normal.z > 0.9f &&
                near_rect(c.x, c.y, 0.1f, 0.7f, 0, 0.7f, 0.25f);
       }},
      {"A lower sides",
       [](const World& w, size_t p, bool f) {
         return f && w.material_id(p) == 2 && std::abs(w.patch(p).normal.y) < 0.1f && centroid(w, p).y < 0.25f;
       }},
      {"B lower sides",
       [](const World& w, size_t p, bool f) {
         return f && w.material_id(p) == 3 && std::abs(w.patch(p).normal.y) < 0.1f && centroid(w, p).y < 0.25f;
       }},
      {"panel", [](const World& w, size_t p, bool) { return w.material_id(p) == 4; }},
  };
}

// Open-area-weighted mean of Le + Ld over a group of sides for two solver seeds, and of the
// path-traced mean over the same open parts.
struct GroupResult {
  double solver = 0, solver_spread = 0, reference = 0, reference_se = 0;
  size_t sides = 0;
  double relative() const { return (solver - reference) / reference; }
  double sigma() const { return std::sqrt(reference_se * reference_se + solver_spread * solver_spread) / reference; }
};

std::vector<GroupResult> compare_groups(const World& world, const World& reference_world,
                                        const std::vector<Group>& groups, long long rays) {
  SolverOptions o;
  o.rays = rays;
  o.threads = 2;
  o.seed = 11;
  const RadianceState a = solve(world, o);
  o.seed = 12;
  const RadianceState b = solve(world, o);
  PathTracer pt(reference_world, PathTracerOptions{});
  Rng rng(5, 1);
  const int samples = std::max(48, static_cast<int>(150000 / reference_world.patch_count()));
  std::vector<GroupResult> out;
  for (const Group& g : groups) {
    GroupResult r;
    double area = 0, sa = 0, sb = 0, ref = 0, var = 0;
    for (size_t p = 0; p < reference_world.patch_count(); ++p)
      for (int front = 0; front < 2; ++front) {
        if (!g.member(reference_world, p, front)) continue;
        const size_t s = side_index(p, front);
        const double w = reference_world.open_area_of(s);
        if (!(w > 0)) continue;
        const PatchEstimate e = open_part_radiance(pt, p, front, samples, rng);
        area += w;
        sa += w * luminance(a.main_radiance(s));
        sb += w * luminance(b.main_radiance(s));
        ref += w * luminance(e.mean);
        var += w * w * luminance(e.std_error) * luminance(e.std_error);
        ++r.sides;
      }
    if (area > 0) {
      r.solver = 0.5 * (sa + sb) / area;
      // Spread of the mean of two seeds: |a - b| / 2 estimates its standard deviation.
      r.solver_spread = 0.5 * std::abs(sa - sb) / area;
      r.reference = ref / area;
      r.reference_se = std::sqrt(var) / area;
    }
    out.push_back(r);
  }
  return out;
}

void expect_close(const std::vector<Group>& groups, const std::vector<GroupResult>& results, double floor_tol,
                  const char* what) {
  for (size_t g = 0; g < groups.size(); ++g) {
    const GroupResult& r = results[g];
    std::printf("%s: %-26s solver %.4f path %.4f +- %.4f  %+.1f%%\n", what, groups[g].name, r.solver, r.reference,
                r.reference_se, 100 * r.relative());
    ASSERT_GT(r.sides, 0u) << groups[g].name;
    ASSERT_GT(r.reference, 0) << groups[g].name;
    EXPECT_LT(std::abs(r.relative()), floor_tol + 4 * r.sigma())
        << what << ": " << groups[g].name << " solver " << r.solver << " path " << r.reference << " +- "
        << r.reference_se << " (" << 100 * r.relative() << "%)";
  }
}

// ---- the buried regions themselves -------------------------------------------------------------

TEST(OpenAreaCells, CentroidsMapBackToTheirCells) {
  for (int n = 1; n <= 7; ++n) {
    std::vector<uint32_t> seen;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i + j < n; ++i)
        for (int upper = 0; upper < (i + j <= n - 2 ? 2 : 1); ++upper) {
          const auto idx = static_cast<uint32_t>((j * n + i) * 2 + upper);
          const auto [b1, b2] = OpenArea::cell_centroid(n, idx);
          EXPECT_EQ(OpenArea::cell_of(n, b1, b2), idx) << n;
          EXPECT_LE(b1 + b2, 1.0f);
          seen.push_back(idx);
        }
    EXPECT_EQ(seen.size(), static_cast<size_t>(n * n));
    // Corners and edges of the triangle fall in valid cells.
    for (auto [b1, b2] : {std::pair{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}, {0.5f, 0.5f}})
      EXPECT_NE(std::find(seen.begin(), seen.end(), OpenArea::cell_of(n, b1, b2)), seen.end());
  }
}

double buried_area(const World& w, const std::function<bool(size_t patch)>& on, bool front) {
  double a = 0;
  for (size_t p = 0; p < w.patch_count(); ++p)
    if (on(p)) a += w.patch(p).area - w.open_area_of(side_index(p, front));
  return a;
}

class ContactRoomBurial : public ::testing::TestWithParam<long long> {};

TEST_P(ContactRoomBurial, BuriedWhereObjectsRestAndNowhereElse) {
  const World w = contact_world(true, GetParam());
  auto floor = [&](size_t p) { return w.material_id(p) == 0 && w.patch(p).normal.y > 0.9f; };
  auto back_wall = [&](size_t p) { return w.material_id(p) == 0 && w.patch(p).normal.z > 0.9f; };
  // The footprints, to within the cells along their outlines (cell edge about 2/32 as loaded).
  const double cell_tol = GetParam() == 0 ? 0.08 : 0.15;
  EXPECT_NEAR(buried_area(w, floor, true), ContactRoom::kAFootprint + ContactRoom::kBFloor,
              cell_tol * (ContactRoom::kAFootprint + ContactRoom::kBFloor));
  EXPECT_NEAR(buried_area(w, back_wall, true), ContactRoom::kBWall, cell_tol * ContactRoom::kBWall);
  for (size_t p = 0; p < w.patch_count(); ++p) {
    const uint32_t m = w.material_id(p);
    const float front = w.open_area().fraction(side_index(p, true)),
                back = w.open_area().fraction(side_index(p, false));
    if (m == 3) {
      // (a cell in a corner where B meets the wall and the floor may stay open: coincident faces)
      EXPECT_LT(back, 0.01f) << "the inside of the closed box B is buried, patch " << p;
    }
    if (m == 2 || m == 3) {
      EXPECT_EQ(front, 1.0f) << "the outside of the boxes is open, patch " << p;
    }
    if (m == 4) {  // the thin panel standing on the floor: lit on both sides, nothing buried
      EXPECT_EQ(front, 1.0f) << p;
      EXPECT_EQ(back, 1.0f) << p;
    }
    if (m == 1) {
      EXPECT_EQ(front, 1.0f) << "the light";
    }
    if (m == 0 && !floor(p) && !back_wall(p)) {
      EXPECT_EQ(front, 1.0f) << "the other walls, patch " << p;
    }
  }
  // No point the camera sees is buried.
  Camera cam = w.scene().camera;
  cam.width = cam.height = 48;
  int visible_buried = 0, visible_whole = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      Hit hit;
      if (!w.caster().intersect(Ray{cam.eye, cam.ray_direction(x + 0.5f, y + 0.5f)}, hit)) continue;
      const size_t side = side_index(hit.prim, hit.front);
      if (!w.open_area().open(side, hit.b1, hit.b2)) ++visible_buried;  // outline cells only
      if (w.open_area().fraction(side) == 0.0f) ++visible_whole;
    }
  EXPECT_EQ(visible_whole, 0);
  EXPECT_LE(visible_buried, cam.width * cam.height / 200);
}

INSTANTIATE_TEST_SUITE_P(AsLoadedAndTessellated, ContactRoomBurial, ::testing::Values(0LL, 2000LL));

TEST(OpenArea, NothingIsBuriedInAFurnaceOrWhenDisabled) {
  // Every surface of a furnace emits: every component lights its inside, every side stays whole,
  // so the solver is exactly the one without contacts (the furnace tests check its results).
  for (const char* name : {"cornell", "room"}) {
    Scene sc = make_builtin_scene(name);
    for (Material& m : sc.materials) m.Le = Rgb{1.0f};
    const World w(std::move(sc));
    for (size_t s = 0; s < 2 * w.patch_count(); ++s)
      ASSERT_EQ(w.open_area().fraction(s), 1.0f) << name << " side " << s;
  }
  const World off = contact_world(false);
  for (size_t s = 0; s < 2 * off.patch_count(); ++s) ASSERT_EQ(off.open_area().fraction(s), 1.0f);
}

TEST(OpenArea, DeterministicAndIndependentOfOrientation) {
  // The same room with every triangle's winding reversed buries the same area on the same sides
  // (front and back swap).
  const World w = contact_world(true, 600);
  Scene flipped = contact_room();
  for (auto& t : flipped.mesh.triangles) std::swap(t[1], t[2]);
  WorldOptions wo;
  wo.tessellation.target_patches = 600;
  const World wf(std::move(flipped), wo);
  const World again = contact_world(true, 600);
  double a = 0, af = 0;
  for (size_t p = 0; p < w.patch_count(); ++p) {
    for (int front = 0; front < 2; ++front) {
      ASSERT_EQ(w.open_area().fraction(side_index(p, front)), again.open_area().fraction(side_index(p, front)));
      a += w.open_area_of(side_index(p, front));
    }
  }
  for (size_t p = 0; p < wf.patch_count(); ++p)
    for (int front = 0; front < 2; ++front) af += wf.open_area_of(side_index(p, front));
  EXPECT_NEAR(af, a, 1e-3 * a);
}

// ---- the solver against the path tracer ----------------------------------------------------

TEST(ContactRoomRadiance, AsLoadedTheFloorAndWallAroundTheBoxesAgreeWithThePathTracer) {
  // Single-quad floor and wall: the partly buried patches themselves.
  const World with = contact_world(true), without = contact_world(false);
  std::vector<Group> groups = contact_room_groups();
  groups.resize(3);  // floor around A, floor around B, wall around B
  const auto r_with = compare_groups(with, with, groups, 1'000'000);
  expect_close(groups, r_with, 0.05, "with contacts");
  const auto r_without = compare_groups(without, with, groups, 1'000'000);
  for (size_t g = 0; g < groups.size(); ++g) {
    std::printf("without contacts: %-26s solver %.4f  %+.1f%%\n", groups[g].name, r_without[g].solver,
                100 * r_without[g].relative());
    EXPECT_LT(r_without[g].relative(), -0.08) << "without contacts " << groups[g].name << " should be dark";
  }
}

TEST(ContactRoomRadiance, At2000PatchesTheFacesAroundTheContactsAgreeWithThePathTracer) {
  const World with = contact_world(true, 2000), without = contact_world(false, 2000);
  const std::vector<Group> groups = contact_room_groups();
  expect_close(groups, compare_groups(with, with, groups, 1'500'000), 0.05, "with contacts");
  const auto r_without = compare_groups(without, with, groups, 1'500'000);
  for (size_t g = 0; g < groups.size(); ++g)  // for the record (README): 2-11% dark
    std::printf("without contacts: %-26s solver %.4f  %+.1f%%\n", groups[g].name, r_without[g].solver,
                100 * r_without[g].relative());
  EXPECT_LT(r_without[2].relative(), -0.05) << "without contacts the wall behind B should be dark";
}

// McGuire's CornellBox-Original: two boxes without bottom faces on a single-quad floor (and one
// face of each box repeated, which clean_mesh drops).
std::vector<Group> mcguire_groups(const Scene& scene) {
  auto mat = [&](const char* name) {
    for (size_t m = 0; m < scene.materials.size(); ++m)
      if (scene.materials[m].name == name) return static_cast<uint32_t>(m);
    return UINT32_MAX;
  };
  const uint32_t floor = mat("floor"), short_box = mat("shortBox"), tall_box = mat("tallBox");
  return {
      {"floor around the boxes",
       [floor](const World& w, size_t p, bool f) {
         const Vec3 c = centroid(w, p);
         // As loaded the floor is two triangles: all of it.
         return f && w.material_id(p) == floor &&
                (w.patch_count() < 100 || near_rect(c.x, c.z, -0.05f, 0.70f, 0.0f, 0.75f, 0.15f) ||
                 near_rect(c.x, c.z, -0.71f, 0.04f, -0.67f, 0.09f, 0.15f));
       }},
      {"box sides near the floor",
       [short_box, tall_box](const World& w, size_t p, bool f) {
         return f && (w.material_id(p) == short_box || w.material_id(p) == tall_box) &&
                std::abs(w.patch(p).normal.y) < 0.1f && centroid(w, p).y < 0.25f;
       }},
  };
}

TEST(McGuireContacts, FloorAndBoxBasesAgreeWithThePathTracerAndBoxInsidesStayDark) {
  const std::string path = scene_path("cornell_box_mcguire/CornellBox-Original.obj");
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " not found (data/scenes is part of the repository)";
  for (long long patches : {0LL, 1500LL}) {
    WorldOptions wo;
    wo.tessellation.target_patches = patches;
    const World with(load_scene(path), wo);
    wo.contacts.enabled = false;
    const World without(load_scene(path), wo);
    std::vector<Group> groups = mcguire_groups(with.scene());
    if (patches == 0) groups.resize(1);  // as loaded, box sides are 2 triangles: discretisation
    const auto r = compare_groups(with, with, groups, patches == 0 ? 1'000'000 : 1'500'000);
    expect_close(groups, r, 0.05, patches == 0 ? "as loaded" : "1500 patches");
    const auto r0 = compare_groups(without, with, groups, patches == 0 ? 1'000'000 : 1'500'000);
    for (size_t g = 0; g < groups.size(); ++g)
      std::printf("without contacts: %-26s solver %.4f  %+.1f%%\n", groups[g].name, r0[g].solver,
                  100 * r0[g].relative());
    EXPECT_LT(r0[0].relative(), -0.05) << "without contacts the floor should be dark (" << patches << " patches)";

    // The insides of the boxes receive nothing in the path tracer; the leak gave them light.
    // What remains comes from the cells along the footprints' outlines classified open.
    SolverOptions o;
    o.rays = 500'000;
    o.threads = 2;
    auto inside_mean = [&](const World& w) {
      const RadianceState st = solve(w, o);
      double inside = 0, area = 0;
      for (size_t p = 0; p < w.patch_count(); ++p) {
        const std::string& name = w.material(p).name;
        if (name != "shortBox" && name != "tallBox") continue;
        inside += w.patch(p).area * luminance(st.side(side_index(p, false)).Ld);
        area += w.patch(p).area;
      }
      return inside / area;
    };
    const double in_with = inside_mean(with), in_without = inside_mean(without);
    std::printf("box insides: %.5f with contacts, %.5f without\n", in_with, in_without);
    EXPECT_LT(in_with, 0.25 * in_without);
  }
}

TEST(StaircaseContacts, NoVisiblePointIsBuried) {
  // A 262k-triangle imported interior: the precomputation finds the insides of its closed
  // objects, and nothing the camera sees.
  METROLUX_REQUIRE_LARGE_SCENE("staircase_bitterli/scene.json");
  const std::string path = test::large_scene_path("staircase_bitterli/scene.json");
  const World w(load_scene(path));
  const OpenAreaStats& st = w.open_area().stats();
  EXPECT_GT(st.buried_sides, 0u);
  Camera cam = w.scene().camera;
  cam.width = 64;
  cam.height = 64 * w.scene().camera.height / std::max(1, w.scene().camera.width);
  int visible = 0, visible_buried = 0, visible_whole = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      Hit hit;
      if (!w.caster().intersect(Ray{cam.eye, cam.ray_direction(x + 0.5f, y + 0.5f)}, hit)) continue;
      ++visible;
      const size_t side = side_index(hit.prim, hit.front);
      if (!w.open_area().open(side, hit.b1, hit.b2)) ++visible_buried;
      if (w.open_area().fraction(side) == 0.0f) ++visible_whole;
    }
  EXPECT_GT(visible, cam.width * cam.height / 2);
  // Cells along an outline are classified at their centroid, so a few visible points fall in
  // cells whose centroid is buried (the patch's radiance is still shown there); a wrongly
  // buried surface would show as whole buried sides or many pixels.
  EXPECT_EQ(visible_whole, 0);
  EXPECT_LE(visible_buried, visible / 200) << "of " << visible << " visible pixels";
}

}  // namespace
}  // namespace metrolux::test

namespace metrolux::test {
namespace {

TEST(ContactRoomRadiance, SolverAgreesWithTheRadiosityReferenceOnOpenParts) {
  // The deterministic piecewise-constant reference (form factors between open parts) is what
  // the solver estimates, with no discretisation gap: they agree per side within noise.
  const World w = contact_world(true);
  const RadiosityReference ref = solve_reference_radiosity(w, 16384, 3);
  SolverOptions o;
  o.rays = 2'000'000;
  o.threads = 2;
  const RadianceState st = solve(w, o);
  double num = 0, den = 0, se2 = 0;
  for (size_t s = 0; s < ref.radiance.size(); ++s) {
    const double r = luminance(ref.radiance[s]);
    if (!(r > 0) || luminance(w.material(s / 2).Le) > 0) continue;
    const double a = w.open_area_of(s), v = luminance(st.main_radiance(s));
    num += a * (v - r) * (v - r);
    den += a * r * r;
    se2 += a * luminance(ref.reflected_std_error[s]) * luminance(ref.reflected_std_error[s]);
  }
  // Measured: 0.028 with the reference's own error 0.025; against a reference that ignores the
  // buried regions the same solve is off by 0.108.
  const double rel = std::sqrt(num / den), ref_alone = std::sqrt(se2 / den);
  EXPECT_LT(rel, std::max(0.05, 1.5 * ref_alone)) << "the reference's own error " << ref_alone;
}

}  // namespace
}  // namespace metrolux::test

namespace metrolux::test {
namespace {

// The image pass (per-pixel direct light plus the solver's indirect Ld_ind interpolated over the
// mesh) against the path tracer, over the pixels that show the floor and the wall around the
// contacts of the contact room (as loaded: the partly buried patches themselves).
TEST(ContactRoomImage, PixelsAroundTheContactsAgreeWithThePathTracer) {
  Camera cam = contact_room().camera;
  cam.width = cam.height = 40;
  auto region_mean = [&](const World& w, const Image& im, double* count = nullptr) {
    double sum = 0, n = 0;
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        Hit hit;
        if (!w.caster().intersect(Ray{cam.eye, cam.ray_direction(x + 0.5f, y + 0.5f)}, hit)) continue;
        const Vec3 q = w.patch(hit.prim).point(hit.b1, hit.b2);
        const bool floor = w.material_id(hit.prim) == 0 && q.y < 1e-3f;
        const bool wall = w.material_id(hit.prim) == 0 && q.z < -1 + 1e-3f;
        const bool near = (floor && (near_rect(q.x, q.z, -0.7f, -0.1f, 0, 0.6f, 0.3f) ||
                                     near_rect(q.x, q.z, 0.1f, 0.7f, -1, -0.5f, 0.3f))) ||
                          (wall && near_rect(q.x, q.y, 0.1f, 0.7f, 0, 0.7f, 0.3f));
        if (!near) continue;
        sum += luminance(im.at(x, y));
        n += 1;
      }
    if (count) *count = n;
    return sum / n;
  };
  const World with = contact_world(true), without = contact_world(false);
  PathTracerOptions pto;
  pto.film.spp = 512;
  pto.film.seed = 3;
  const Image ref = PathTracer(with, pto).render(cam).image;
  double pixels = 0;
  const double r = region_mean(with, ref, &pixels);
  ASSERT_GT(pixels, 100);
  SolverOptions so;
  so.rays = 1'000'000;
  so.threads = 2;
  ImagePassOptions po;
  po.spp = 16;
  po.glossy_spp = 0;
  const double v_with = region_mean(with, solve_and_compose(with, cam, so, po, 7).image);
  const double v_without = region_mean(without, solve_and_compose(without, cam, so, po, 7).image);
  std::printf("image around the contacts (%g pixels): path %.4f, with contacts %+.1f%%, without %+.1f%%\n", pixels, r,
              100 * (v_with - r) / r, 100 * (v_without - r) / r);
  // Measured: -3.2% with contacts (the interpolated indirect part of single-quad patches),
  // -10.5% without.
  EXPECT_LT(std::abs(v_with - r) / r, 0.05);
  EXPECT_LT((v_without - r) / r, -0.06);
}

}  // namespace
}  // namespace metrolux::test
