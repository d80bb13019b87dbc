// --patches auto (solver/auto_patches.h): the budget rule, and on a room whose floor and walls
// are single quads (tests/data/quad_room) that the big faces are split to the budget, that the
// pilot's contrast refinement puts small patches along the shadow and contact edges of the box
// resting on the floor rather than in the open floor, and that the result does not depend on the
// thread count.
#include "metrolux/geometry/tessellate.h"
#include "metrolux/scene/load.h"
#include "metrolux/solver/auto_patches.h"
#include "metrolux/solver/burn_in.h"
#include "solver_test_util.h"
#include "support/test_paths.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <map>

namespace metrolux {
namespace {

TEST(AutoPatches, BudgetFollowsTheRays) {
  SolverOptions s;
  AutoPatchOptions o;
  s.rays = 1'000'000;
  EXPECT_EQ(auto_patch_budget(s, o), 15625);  // 64 rays per patch
  s.rays = 1000;
  EXPECT_EQ(auto_patch_budget(s, o), o.min_patches);
  s.rays = 1'000'000'000'000;
  EXPECT_EQ(auto_patch_budget(s, o), o.max_patches);
  s.rays = 1000;
  s.time_seconds = 2;
  EXPECT_EQ(auto_patch_budget(s, o), static_cast<long long>(2 * o.nominal_rays_per_second / 64));
}

std::string quad_room() { return test::source_dir() + "/tests/data/quad_room/room.obj"; }

struct FloorAreas {
  double near_box = 0, open = 0;  // mean patch area
};

// Floor patches within 0.1 of the outline of the box resting at x in [0.6, 1.4], z in [3.2, 4.0]
// (where its shadow and contact edges are), against open floor patches at least 0.5 away from
// every object (x in [2, 3.6], z in [3.3, 4.6]: right of the box, in front of the table).
FloorAreas floor_areas(const World& world) {
  FloorAreas f;
  size_t n_near = 0, n_open = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) {
    if (world.material(p).name != "floor") continue;
    Vec3 c = world.mesh().centroid(p);
    float dx = std::max({0.6f - c.x, c.x - 1.4f, 0.0f}), dz = std::max({3.2f - c.z, c.z - 4.0f, 0.0f});
    float outside = std::sqrt(dx * dx + dz * dz);
    float inside = std::min({c.x - 0.6f, 1.4f - c.x, c.z - 3.2f, 4.0f - c.z});
    bool near_outline = outside > 0 ? outside < 0.1f : inside < 0.1f;
    // The open floor: right of the box, in front of the table (z > 3.1), off the walls.
    bool open = c.x > 2.0f && c.x < 3.6f && c.z > 3.3f && c.z < 4.6f && outside > 0.5f;
    if (near_outline) {
      f.near_box += world.patch(p).area;
      ++n_near;
    }
    if (open) {
      f.open += world.patch(p).area;
      ++n_open;
    }
  }
  EXPECT_GT(n_near, 20u);
  EXPECT_GT(n_open, 20u);
  f.near_box /= double(std::max<size_t>(n_near, 1));
  f.open /= double(std::max<size_t>(n_open, 1));
  return f;
}

TEST(AutoPatches, QuadRoomIsSplitAndRefinedAtTheContactEdges) {
  SolverOptions s;
  s.rays = 600'000;
  s.threads = 2;
  AutoPatchStats st;
  const std::unique_ptr<World> built = build_auto_patch_world(load_scene(quad_room()), s, {}, &st);
  const World& world = *built;
  EXPECT_EQ(st.input_triangles, 98u);
  EXPECT_EQ(st.budget_patches, 600'000 / 64);
  EXPECT_GE(world.patch_count(), size_t(st.budget_patches));
  EXPECT_LE(world.patch_count(), size_t(2 * st.budget_patches));
  EXPECT_GT(st.marked, 50u);
  EXPECT_NEAR(total_area(world.mesh()), total_area(load_scene(quad_room()).mesh), 1e-3);
  FloorAreas f = floor_areas(world);
  EXPECT_LT(f.near_box, 0.5 * f.open) << "near the box " << f.near_box << ", open floor " << f.open;

  // Same seed, other thread count: the same patches.
  s.threads = 1;
  const std::unique_ptr<World> rebuilt = build_auto_patch_world(load_scene(quad_room()), s);
  const World& again = *rebuilt;
  ASSERT_EQ(again.patch_count(), world.patch_count());
  for (size_t p = 0; p < world.patch_count(); p += 97)
    EXPECT_EQ(again.mesh().centroid(p), world.mesh().centroid(p)) << p;
}

// Carry-over (step 6): a mesh refined by bisection, tessellated further and reordered finds
// every piece's parent, and the pieces of a parent tile it (their areas sum to its area). The
// quad room's boxes rest on the floor, so coincident faces of other materials and facings are
// there to be told apart.
TEST(AutoPatches, EveryPieceFindsTheTriangleItWasSplitFrom) {
  TriangleMesh coarse = load_scene(quad_room()).mesh;
  TessellationOptions t;
  t.target_patches = 800;
  t.morton_order = false;
  tessellate(coarse, t);
  TriangleMesh fine = coarse;
  refine_triangles(fine, {0, 5, 17, 100, 300}, 1.0 / 16);
  t.target_patches = 6000;
  tessellate(fine, t);
  morton_reorder(fine);
  ASSERT_GT(fine.triangle_count(), 5000u);
  const std::vector<uint32_t> parent = parent_triangles(coarse, fine);
  ASSERT_EQ(parent.size(), fine.triangle_count());
  std::vector<double> area(coarse.triangle_count(), 0);
  for (size_t f = 0; f < parent.size(); ++f) {
    ASSERT_NE(parent[f], UINT32_MAX) << "piece " << f << " at " << fine.centroid(f).x << "," << fine.centroid(f).y
                                     << "," << fine.centroid(f).z;
    EXPECT_EQ(fine.material_ids[f], coarse.material_ids[parent[f]]);
    EXPECT_GT(dot(fine.cross_normal(f), coarse.cross_normal(parent[f])), 0);
    area[parent[f]] += fine.area(f);
  }
  for (size_t c = 0; c < area.size(); ++c) EXPECT_NEAR(area[c], coarse.area(c), 1e-4 * coarse.area(c) + 1e-9) << c;
  // A triangle of the other facing, or moved off the plane, has no parent.
  TriangleMesh other = coarse;
  std::swap(other.triangles[0][1], other.triangles[0][2]);
  for (Vec3& p : other.positions) p.y += 0.01f;
  EXPECT_EQ(parent_triangles(coarse, other)[0], UINT32_MAX);
}

// Power-weighted relative L1 distance of a state's Ld to a reference state's on the same world.
double relative_l1(const RadianceState& a, const RadianceState& ref) {
  double num = 0, den = 0;
  for (size_t s = 0; s < a.side_count(); ++s) {
    const double area = a.world().patch(s / 2).area;
    num += area * std::abs(double(luminance(a.side(s).Ld)) - luminance(ref.side(s).Ld));
    den += area * luminance(ref.side(s).Ld);
  }
  return num / den;
}

// The same over regions (the sides of one material facing one way, e.g. the floor's top): the
// area-weighted mean Ld of each region against the reference's, weighted by the region's power.
double region_relative_l1(const RadianceState& a, const RadianceState& ref) {
  std::map<std::pair<uint32_t, size_t>, std::array<double, 3>> regions;  // (material, side) -> A Ld, A Ld_ref, A
  const World& world = a.world();
  for (size_t s = 0; s < a.side_count(); ++s) {
    const double area = world.patch(s / 2).area;
    const Vec3 n = a.side_normal(s);
    const size_t axis = std::abs(n.x) > 0.9f   ? (n.x > 0 ? 0 : 1)
                        : std::abs(n.y) > 0.9f ? (n.y > 0 ? 2 : 3)
                        : std::abs(n.z) > 0.9f ? (n.z > 0 ? 4 : 5)
                                               : 6;
    auto& r = regions[{world.material_id(s / 2), axis}];
    r[0] += area * luminance(a.side(s).Ld);
    r[1] += area * luminance(ref.side(s).Ld);
    r[2] += area;
  }
  double num = 0, den = 0;
  for (const auto& [key, r] : regions) {
    num += std::abs(r[0] - r[1]);
    den += r[1];
  }
  return num / den;
}

// The start carried over from the pilot is much closer to the solution than emission alone (at
// relative error 1), within the kSeededStartError that shortens the burn-in (burn_in.h); and a
// solve from it agrees with a solve from scratch within their noise (the start is a starting
// radiance only: an estimator that kept it, or its coarse patches, would be off by far more).
TEST(AutoPatches, TheCarriedOverStartIsCloseAndLeavesTheSolutionUnchanged) {
  SolverOptions s;
  s.rays = 200'000;
  s.threads = 2;
  std::optional<RadianceState> start;
  AutoPatchStats st;
  const std::unique_ptr<World> built = build_auto_patch_world(load_scene(quad_room()), s, {}, &st, nullptr, {}, &start);
  const World& world = *built;
  ASSERT_TRUE(start.has_value());
  EXPECT_EQ(st.carried_patches, world.patch_count());
  SolverOptions ref_options = s;
  ref_options.method = SolverMethod::shooting;
  ref_options.rays = 2000 * static_cast<long long>(world.patch_count());
  ref_options.seed = 99;
  const RadianceState ref = solve(world, ref_options);
  const double e0 = relative_l1(*start, ref), e0_regions = region_relative_l1(*start, ref);
  std::printf("start error: per patch %.4f, per region %.4f (reference noise per patch %.4f)\n", e0, e0_regions,
              1 / std::sqrt(2000.0));
  EXPECT_LT(e0_regions, kSeededStartError) << "start's distance to the solution";

  // Solves of the budget from scratch and from the start, 4 seeds each: the reflected power and
  // the mean Ld of the floor agree within 5 standard errors of their difference.
  for (SolverMethod method : {SolverMethod::metropolis, SolverMethod::shooting}) {
    std::vector<double> power[2], floor[2];
    for (int seeded = 0; seeded < 2; ++seeded)
      for (int k = 0; k < 4; ++k) {
        SolverOptions o = s;
        o.method = method;
        o.seed = 500 + 13 * k;
        const RadianceState r = solve(world, o, nullptr, {}, seeded ? &*start : nullptr);
        power[seeded].push_back(test::total_power(r));
        double f = 0, a = 0;
        for (size_t p = 0; p < world.patch_count(); ++p)
          if (world.material(p).name == "floor") {
            f += world.patch(p).area * luminance(r.side(side_index(p, true)).Ld);
            a += world.patch(p).area;
          }
        floor[seeded].push_back(f / a);
      }
    for (auto* v : {power, floor}) {
      const double m0 = test::mean(v[0]), m1 = test::mean(v[1]);
      const double se =
          std::sqrt((std::pow(test::sample_stddev(v[0]), 2) + std::pow(test::sample_stddev(v[1]), 2)) / 4);
      EXPECT_NEAR(m1, m0, std::max(5 * se, 1e-3 * m0)) << to_string(method) << (v == power ? " power" : " floor Ld");
    }
  }
}

}  // namespace
}  // namespace metrolux
