// --patches auto (solver/auto_patches.h): the budget rule, and on a room whose floor and walls
// are single quads (tests/data/quad_room) that the big faces are split to the budget, that the
// pilot's contrast refinement puts small patches along the shadow and contact edges of the box
// resting on the floor rather than in the open floor, and that the result does not depend on the
// thread count.
#include "metrolux/scene/load.h"
#include "metrolux/solver/auto_patches.h"
#include "support/test_paths.h"

#include <gtest/gtest.h>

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
    if (near_outline) { f.near_box += world.patch(p).area; ++n_near; }
    if (open) { f.open += world.patch(p).area; ++n_open; }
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

}  // namespace
}  // namespace metrolux
