// world/memory_footprint.h and the compact storage behind it: the figure is the sum of the real
// containers, the BVH is counted and shares the mesh's buffers, patch geometry comes from the
// shared vertices bit for bit, and only curved patches store corner normals (the right ones).
#include "metrolux/world/memory_footprint.h"

#include "metrolux/scene/builtin.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

World make(const char* name, long long patches) {
  WorldOptions o;
  o.tessellation.target_patches = patches;
  return World(make_builtin_scene(name), o);
}

uint64_t part(const MemoryFootprint& m, const std::string& name) {
  for (const MemoryPart& p : m.parts)
    if (p.name == name) return p.bytes;
  ADD_FAILURE() << "no part " << name;
  return 0;
}

TEST(MemoryFootprint, SumsTheWorldsContainersAndTheSolverState) {
  const World world = make("cornell", 20000);
  const MemoryFootprint m = memory_footprint(world, 100);
  const TriangleMesh& mesh = world.mesh();
  EXPECT_EQ(m.patches, world.patch_count());
  EXPECT_EQ(part(m, "mesh"), mesh.memory_bytes());
  EXPECT_GE(mesh.memory_bytes(), mesh.positions.size() * sizeof(Vec3) + mesh.triangles.size() * 12 +
                                     mesh.material_ids.size() * sizeof(uint32_t));
  EXPECT_EQ(part(m, "patch frames"), world.patch_count() * sizeof(PatchFrame));
  EXPECT_EQ(part(m, "open area"), world.open_area().memory_bytes());
  EXPECT_GE(world.open_area().memory_bytes(), 2 * world.patch_count() * sizeof(float));
  EXPECT_EQ(part(m, "bvh"), world.caster().memory_bytes());
  EXPECT_EQ(part(m, "solver state"), 100 * world.patch_count());
  uint64_t sum = 0;
  for (const MemoryPart& p : m.parts) sum += p.bytes;
  EXPECT_EQ(m.total_bytes(), sum);
  EXPECT_DOUBLE_EQ(m.bytes_per_patch(), static_cast<double>(sum) / static_cast<double>(world.patch_count()));
  EXPECT_GT(peak_rss_bytes(), m.total_bytes() - part(m, "solver state"));  // it is all resident somewhere
}

TEST(MemoryFootprint, TheBvhIsCountedGrowsWithThePatchesAndSharesTheMeshBuffers) {
  const World small = make("cornell", 2000), large = make("cornell", 40000);
  EXPECT_GT(small.caster().memory_bytes(), 0u);
  EXPECT_GT(large.caster().memory_bytes(), 10 * small.caster().memory_bytes());
  // A caster over an unpadded copy of the mesh must copy its vertices and indices (24 bytes a
  // triangle at least): the World's own caster, sharing them, holds that much less.
  const TriangleMesh copy = large.mesh();  // a copied vector has no spare capacity
  ASSERT_EQ(copy.positions.capacity(), copy.positions.size());
  const auto copying = make_embree_caster(copy);
  EXPECT_GE(copying->memory_bytes(),
            large.caster().memory_bytes() + copy.positions.size() * sizeof(Vec3) + copy.triangles.size() * 12);
}

TEST(MemoryFootprint, PatchGeometryComesFromTheSharedVerticesBitForBit) {
  const World world = make("room", 5000);
  const TriangleMesh& mesh = world.mesh();
  for (size_t p = 0; p < world.patch_count(); p += 7) {
    const PatchGeometry g = world.patch(p);
    const Vec3 v0 = mesh.vertex(p, 0), v1 = mesh.vertex(p, 1), v2 = mesh.vertex(p, 2);
    EXPECT_EQ(g.p0, v0);
    EXPECT_EQ(g.e1, v1 - v0);
    EXPECT_EQ(g.e2, v2 - v0);
    const Vec3 c = cross(v1 - v0, v2 - v0);
    EXPECT_EQ(g.area, 0.5f * length(c));
    EXPECT_EQ(g.normal, c / length(c));
    EXPECT_EQ(world.patch_normal(p), g.normal);
  }
}

TEST(MemoryFootprint, FlatPatchesStoreNoCornerNormals) {
  const World box = make("furnace", 3000);  // a cube: every patch flat
  EXPECT_EQ(box.shading_normal_bytes(), 0u);
  for (size_t p = 0; p < box.patch_count(); p += 5) EXPECT_EQ(box.shading_normal(p, 0.2f, 0.3f), box.patch_normal(p));
}

TEST(MemoryFootprint, CurvedPatchesKeepTheirOwnCornerNormals) {
  // The unit icosphere: smooth normals along the radius, interpolated over each patch from its
  // corners, so a shading normal is closer to the radial direction than the patch's flat
  // normal is; a patch reading another patch's corners would be far off.
  const World sphere = make("furnace_sphere", 0);
  EXPECT_GT(sphere.shading_normal_bytes(), 0u);
  size_t closer = 0;
  for (size_t p = 0; p < sphere.patch_count(); ++p) {
    const PatchGeometry g = sphere.patch(p);
    const float b1 = 0.8f, b2 = 0.1f;  // near corner 1
    Vec3 radial = normalize(g.point(b1, b2));
    if (dot(radial, g.normal) < 0) radial = -radial;  // on the geometric normal's side
    const Vec3 ns = sphere.shading_normal(p, b1, b2);
    ASSERT_GT(dot(ns, radial), 0.995f) << "patch " << p;
    closer += dot(ns, radial) > dot(g.normal, radial);
  }
  EXPECT_GE(closer, sphere.patch_count() * 95 / 100);
}

}  // namespace
}  // namespace metrolux
