// The ray counter: every closest-hit and occlusion query of the Embree caster counts once,
// from any thread, and rejected (non-finite) rays do not count.
#include "metrolux/bench/procedural_mesh.h"
#include "metrolux/raycast/ray_counter.h"
#include "metrolux/raycast/raycaster.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace metrolux {
namespace {

TEST(RayCounter, CountsEveryQueryFromEveryThread) {
  const TriangleMesh mesh = make_procedural_mesh(2000, 7);
  auto caster = make_embree_caster(mesh);
  const Bounds b = bounds_of(mesh);
  const Ray ray{b.center(), Vec3{0.3f, 0.5f, 0.8f}};

  uint64_t before = total_rays_cast();
  Hit hit;
  for (int i = 0; i < 1000; ++i) caster->intersect(ray, hit);
  for (int i = 0; i < 500; ++i) caster->occluded(ray);
  EXPECT_EQ(total_rays_cast() - before, 1500u);

  // The batch queries count every ray they cast (300: more than one Embree stream chunk).
  before = total_rays_cast();
  const std::vector<Ray> batch(300, ray);
  std::vector<Hit> hits(batch.size());
  std::vector<uint8_t> blocked(batch.size());
  caster->intersect_many(batch, hits, RayCoherence::coherent);
  caster->occluded_many(batch, blocked);
  EXPECT_EQ(total_rays_cast() - before, 600u);

  before = total_rays_cast();
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      Hit h;
      for (int i = 0; i < 2500; ++i) caster->intersect(ray, h);
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(total_rays_cast() - before, 10000u);

#ifdef NDEBUG  // debug builds assert on non-finite rays instead (embree_caster_test's death test)
  before = total_rays_cast();
  const Ray bad{Vec3{NAN, 0, 0}, Vec3{0, 0, 1}};
  EXPECT_FALSE(caster->intersect(bad, hit));
  EXPECT_EQ(total_rays_cast() - before, 0u) << "a rejected ray is never cast";
#endif
}

}  // namespace
}  // namespace metrolux
