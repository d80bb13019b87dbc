// World (world/world.h, docs/DESIGN.md §2.1): not copyable or movable (its caster refers to its
// own mesh; solver and renderer keep pointers to it), patch geometry consistent with the mesh,
// the caster it owns finds its patches, and shading normals are unit and on the front side.
#include "metrolux/world/world.h"

#include "metrolux/scene/builtin.h"

#include <gtest/gtest.h>

#include <memory>
#include <type_traits>

namespace metrolux {
namespace {

static_assert(!std::is_copy_constructible_v<World> && !std::is_copy_assignable_v<World>);
static_assert(!std::is_move_constructible_v<World> && !std::is_move_assignable_v<World>);

World make(const char* name, long long patches) {
  WorldOptions o;
  o.tessellation.target_patches = patches;
  return World(make_builtin_scene(name), o);  // guaranteed copy elision: no move needed
}

TEST(World, PatchesMatchTheMeshAndTheCasterFindsThem) {
  const World world = make("furnace", 2000);
  ASSERT_EQ(world.patch_count(), world.mesh().triangle_count());
  double area = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) {
    const PatchGeometry& g = world.patch(p);
    EXPECT_NEAR(length(g.normal), 1.0f, 1e-5f);
    EXPECT_NEAR(g.area, world.mesh().area(p), 1e-6 * (1 + world.mesh().area(p)));
    area += g.area;
    // A ray toward the patch's centroid from inside the closed box lands on it (or, at a shared
    // edge, on a neighbour at the same distance).
    const Vec3 c = g.point(1.0f / 3, 1.0f / 3);
    const Vec3 from{0.5f, 0.5f, 0.5f};
    Ray ray{from, normalize(c - from)};
    Hit hit;
    ASSERT_TRUE(world.caster().intersect(ray, hit)) << "patch " << p;
    EXPECT_NEAR(hit.t, length(c - from), 1e-4f) << "patch " << p;
  }
  EXPECT_NEAR(area, 6.0, 1e-3);  // the unit cube
  EXPECT_GT(world.scene_scale(), 1.7f);
}

TEST(World, OwnedThroughAPointerItStaysValidWhereverThePointerGoes) {
  auto world = std::make_unique<World>(make_builtin_scene("cornell"));
  std::unique_ptr<World> moved = std::move(world);  // the World itself does not move
  Ray ray{Vec3{278, 273, -800}, Vec3{0, 0, 1}};
  Hit hit;
  ASSERT_TRUE(moved->caster().intersect(ray, hit));
  EXPECT_LT(hit.prim, moved->patch_count());
  for (size_t p = 0; p < moved->patch_count(); ++p) {
    const Vec3 n = moved->shading_normal(p, 0.25f, 0.25f);
    EXPECT_NEAR(length(n), 1.0f, 1e-5f);
    EXPECT_GE(dot(n, moved->patch(p).normal), 0.0f);
  }
}

}  // namespace
}  // namespace metrolux
