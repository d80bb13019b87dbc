#include "metrolux/bench/procedural_mesh.h"
#include "metrolux/bench/throughput.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/solver/solver.h"
#include "metrolux/world/world.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

TEST(ProceduralMesh, SizeNearTargetAndClosed) {
  for (size_t target : {1000u, 25000u}) {
    TriangleMesh mesh = make_procedural_mesh(target, 1);
    EXPECT_NEAR(double(mesh.triangle_count()), double(target), 0.1 * double(target));
    EXPECT_EQ(mesh.material_ids.size(), mesh.triangle_count());
    for (size_t i = 0; i < mesh.triangle_count(); ++i) ASSERT_GT(mesh.area(i), 0) << i;
  }
}

TEST(ProceduralMesh, DeterministicInSeed) {
  auto a = make_procedural_mesh(2000, 5), b = make_procedural_mesh(2000, 5), c = make_procedural_mesh(2000, 6);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_NE(a.positions, c.positions);
}

TEST(SurfaceRays, StartOnTheMeshAndAreDeterministic) {
  TriangleMesh mesh = make_procedural_mesh(2000, 2);
  auto rays = make_surface_rays(mesh, 5000, 9);
  auto again = make_surface_rays(mesh, 5000, 9);
  ASSERT_EQ(rays.size(), 5000u);
  for (size_t i = 0; i < rays.size(); ++i) {
    ASSERT_EQ(rays[i].org, again[i].org);
    EXPECT_NEAR(length(rays[i].dir), 1.0f, 1e-5f);
    EXPECT_LE(max_abs_component(rays[i].org), 1.0f + 1e-4f);  // inside the room [-1,1]^3
  }
}

TEST(RawThroughput, ClosedRoomEveryRayHits) {
  TriangleMesh mesh = make_procedural_mesh(3000, 3);
  auto caster = make_embree_caster(mesh);
  for (int threads : {1, 2}) {
    RaycastBenchResult r = measure_raw_throughput(mesh, *caster, threads, 50000, 4);
    EXPECT_EQ(r.rays, 50000u);
    EXPECT_EQ(r.threads, threads);
    EXPECT_GT(r.seconds, 0);
    EXPECT_GT(r.cpu_seconds, 0);
    EXPECT_NEAR(r.mrays_per_s, 50000 / r.seconds * 1e-6, 1e-9 * r.mrays_per_s);
    // Rays leaving the inside of the room all hit; rays leaving the outside of the room's walls
    // (half of the room's share) escape. So 0 < misses < half of the rays.
    EXPECT_GT(r.hit_fraction, 0.5);
    EXPECT_LT(r.hit_fraction, 1.0);
  }
}

// The solver's own rays and its mapping's rate on a solved room: rays start inside the room and
// (the room being closed) all hit; the mapping casts one ray per point that gives a ray.
TEST(SolverRays, FromTheMappingAndCastLikeTheSolver) {
  WorldOptions wo;
  wo.tessellation.target_patches = 2000;
  const World world(make_builtin_scene("room"), wo);
  SolverOptions o;
  o.rays = 40000;
  o.threads = 1;
  const RadianceState state = solve(world, o);
  const BasicMethod basic(world, state);
  const std::vector<Ray> rays = make_solver_rays(basic, 5000, 3);
  ASSERT_EQ(rays.size(), 5000u);
  EXPECT_EQ(make_solver_rays(basic, 5000, 3)[4999].dir, rays[4999].dir);  // deterministic
  for (const Ray& r : rays) ASSERT_NEAR(length(r.dir), 1.0f, 1e-5f);
  const RaycastBenchResult raw = measure_cast_throughput(world.caster(), rays, 1);
  EXPECT_EQ(raw.rays, 5000u);
  EXPECT_GT(raw.hit_fraction, 0.999);
  const RaycastBenchResult map = measure_map_throughput(basic, 2, 20000, 3);
  EXPECT_GT(map.rays, 20000u * 9 / 10);  // the points that gave a ray (few fall in buried parts)
  EXPECT_LE(map.rays, 20000u);
  EXPECT_GT(map.hit_fraction, 0.9);  // transfers over points
  EXPECT_GT(map.cpu_seconds, 0);
}

}  // namespace
}  // namespace metrolux
