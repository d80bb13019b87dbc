// Embree against the brute-force reference on random rays (docs/DESIGN.md §11.4).
#include "random_mesh.h"

#include "metrolux/raycast/raycaster.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <span>
#include <vector>

namespace metrolux {
namespace {

struct RaySet {
  TriangleMesh mesh = test::random_mesh(300, 42);
  std::vector<Ray> rays;
  RaySet() {
    Rng rng(7, 3);
    for (int i = 0; i < 10000; ++i) {
      Vec3 org{1.9f * rng.uniform() - 0.95f, 1.9f * rng.uniform() - 0.95f, 1.9f * rng.uniform() - 0.95f};
      // Direction lengths vary: t is in units of |dir|.
      Vec3 dir = test::uniform_sphere(rng) * (0.25f + 2.0f * rng.uniform());
      rays.push_back(Ray{org, dir});
    }
  }
};

const RaySet& ray_set() {
  static RaySet set;
  return set;
}

TEST(EmbreeCaster, ClosestHitAgreesWithBruteForce) {
  const RaySet& s = ray_set();
  auto embree = make_embree_caster(s.mesh);
  auto brute = make_brute_force_caster(s.mesh);
  int ties = 0, same = 0;
  for (const Ray& ray : s.rays) {
    Hit he, hb;
    bool got_e = embree->intersect(ray, he), got_b = brute->intersect(ray, hb);
    // Every origin is inside the closed room, so both must hit.
    ASSERT_TRUE(got_e);
    ASSERT_TRUE(got_b);
    EXPECT_NEAR(he.t, hb.t, 1e-4f * hb.t) << "prims " << he.prim << " vs " << hb.prim;
    if (he.prim == hb.prim) {
      ++same;
      EXPECT_NEAR(he.b1, hb.b1, 1e-4f);
      EXPECT_NEAR(he.b2, hb.b2, 1e-4f);
      EXPECT_EQ(he.front, hb.front);
    } else {
      ++ties;  // a ray through a shared edge or a crossing of two triangles: t agrees (above)
    }
    EXPECT_EQ(he.front, dot(ray.dir, s.mesh.cross_normal(he.prim)) < 0.0f);
  }
  EXPECT_LE(ties, 10) << "prim disagreements should be rare edge/crossing ties";
  EXPECT_GE(same, 9990);
}

TEST(EmbreeCaster, OccludedAgreesWithBruteForce) {
  const RaySet& s = ray_set();
  auto embree = make_embree_caster(s.mesh);
  auto brute = make_brute_force_caster(s.mesh);
  Rng rng(11, 5);
  int blocked = 0, tested = 0;
  for (const Ray& base : s.rays) {
    Hit hb;
    ASSERT_TRUE(brute->intersect(base, hb));
    // tfar well away from the closest hit so the expected answer is unambiguous.
    Ray ray = base;
    bool expect_blocked = rng.uniform() < 0.5f;
    ray.tfar = hb.t * (expect_blocked ? 1.05f + rng.uniform() : 0.95f * rng.uniform());
    ++tested;
    blocked += expect_blocked;
    EXPECT_EQ(embree->occluded(ray), expect_blocked);
    EXPECT_EQ(brute->occluded(ray), expect_blocked);
    Hit he;
    EXPECT_EQ(embree->intersect(ray, he), expect_blocked);  // closest hit also respects tfar
  }
  EXPECT_GT(blocked, tested / 3);
  EXPECT_LT(blocked, 2 * tested / 3);
}

TEST(EmbreeCaster, TnearSkipsNearerSurfaces) {
  const RaySet& s = ray_set();
  auto embree = make_embree_caster(s.mesh);
  auto brute = make_brute_force_caster(s.mesh);
  for (size_t i = 0; i < 500; ++i) {
    Ray ray = s.rays[i];
    Hit first;
    ASSERT_TRUE(brute->intersect(ray, first));
    ray.tnear = first.t * 1.001f;
    Hit he, hb;
    bool got_e = embree->intersect(ray, he), got_b = brute->intersect(ray, hb);
    ASSERT_EQ(got_e, got_b);
    if (got_b) {
      EXPECT_GT(he.t, ray.tnear);
      EXPECT_NEAR(he.t, hb.t, 1e-4f * hb.t);
    }
  }
}

TEST(EmbreeCaster, ConcurrentQueriesMatchSerial) {
  const RaySet& s = ray_set();
  auto embree = make_embree_caster(s.mesh);
  std::vector<Hit> serial(s.rays.size()), parallel(s.rays.size());
  for (size_t i = 0; i < s.rays.size(); ++i) embree->intersect(s.rays[i], serial[i]);
  tbb::parallel_for(size_t{0}, s.rays.size(), [&](size_t i) { embree->intersect(s.rays[i], parallel[i]); });
  for (size_t i = 0; i < s.rays.size(); ++i) {
    ASSERT_EQ(serial[i].prim, parallel[i].prim);
    ASSERT_EQ(serial[i].t, parallel[i].t);
  }
}

// The batch query answers every ray as the one-ray query does, bit for bit (the solver's
// batched shooting relies on it for identical results), including misses, for any batch size
// (Embree's stream takes chunks of 64).
TEST(EmbreeCaster, IntersectManyMatchesIntersect) {
  const RaySet& s = ray_set();
  auto embree = make_embree_caster(s.mesh);
  for (size_t batch : {1u, 7u, 64u, 200u}) {
    std::vector<Hit> many(batch);
    for (size_t begin = 0; begin + batch <= s.rays.size(); begin += batch) {
      many.assign(batch, Hit{{}, 5.0f});  // garbage that must be overwritten
      embree->intersect_many(std::span<const Ray>(s.rays.data() + begin, batch), many);
      for (size_t i = 0; i < batch; ++i) {
        Hit one;
        const bool got = embree->intersect(s.rays[begin + i], one);
        ASSERT_EQ(got, many[i].valid()) << begin + i;
        ASSERT_EQ(one.prim, many[i].prim);
        if (!got) continue;
        ASSERT_EQ(one.t, many[i].t);
        ASSERT_EQ(one.b1, many[i].b1);
        ASSERT_EQ(one.b2, many[i].b2);
        ASSERT_EQ(one.front, many[i].front);
      }
    }
  }
  // The default (one intersect per ray) agrees with the brute-force caster's intersect too.
  auto brute = make_brute_force_caster(s.mesh);
  std::vector<Hit> many(100);
  brute->intersect_many(std::span<const Ray>(s.rays.data(), 100), many);
  for (size_t i = 0; i < 100; ++i) {
    Hit one;
    ASSERT_EQ(brute->intersect(s.rays[i], one), many[i].valid());
    ASSERT_EQ(one.prim, many[i].prim);
  }
}

// Flagged coherent (Embree traces the stream as packets) the batch query finds the same closest
// hits, but for a tie (a ray through a shared edge, two triangles at one t) it may report the
// other triangle: t agrees, the triangle nearly always.
TEST(EmbreeCaster, CoherentIntersectManyFindsTheSameHits) {
  const RaySet& s = ray_set();
  auto embree = make_embree_caster(s.mesh);
  std::vector<Hit> many(s.rays.size());
  embree->intersect_many(s.rays, many, RayCoherence::coherent);
  int other = 0;
  for (size_t i = 0; i < s.rays.size(); ++i) {
    Hit one;
    ASSERT_EQ(embree->intersect(s.rays[i], one), many[i].valid()) << i;
    ASSERT_NEAR(one.t, many[i].t, 1e-5f * one.t) << i;
    other += one.prim != many[i].prim;
  }
  EXPECT_LE(other, 10);
}

// The batch occlusion query answers every ray as occluded does, on both casters: empty spans,
// any batch size (Embree's stream takes chunks of 64), rays with tfar limits before and after
// their closest hit, rays with a skipped triangle, and rays that miss.
TEST(EmbreeCaster, OccludedManyMatchesOccluded) {
  const RaySet& s = ray_set();
  auto embree = make_embree_caster(s.mesh);
  auto brute = make_brute_force_caster(s.mesh);
  std::vector<Ray> rays;
  Rng rng(13, 2);
  for (size_t i = 0; i < 2000; ++i) {
    Ray ray = s.rays[i];
    Hit hb;
    ASSERT_TRUE(brute->intersect(ray, hb));
    switch (i % 4) {
      case 0:
        ray.tfar = hb.t * 0.95f * rng.uniform();
        break;  // short of the hit: free
      case 1:
        ray.tfar = hb.t * (1.05f + rng.uniform());
        break;  // past it: blocked
      case 2:
        ray.skip = hb.prim;
        ray.tfar = hb.t * 1.05f;
        break;  // the hit skipped
      default:
        ray.org = ray.org + ray.dir * 100.0f;
        break;  // outside: mostly misses
    }
    rays.push_back(ray);
  }
  for (const RayCaster* caster : {embree.get(), brute.get()}) {
    caster->occluded_many(std::span<const Ray>(), std::span<uint8_t>());  // an empty span is fine
    for (size_t batch : {1u, 5u, 64u, 300u}) {
      std::vector<uint8_t> blocked(batch);
      int free = 0, hit = 0;
      for (size_t begin = 0; begin + batch <= rays.size(); begin += batch) {
        blocked.assign(batch, 7);  // garbage that must be overwritten
        caster->occluded_many(std::span<const Ray>(rays.data() + begin, batch), blocked);
        for (size_t i = 0; i < batch; ++i) {
          ASSERT_EQ(blocked[i], caster->occluded(rays[begin + i]) ? 1 : 0) << "ray " << begin + i << " batch " << batch;
          (blocked[i] ? hit : free) += 1;
        }
      }
      EXPECT_GT(free, 300);
      EXPECT_GT(hit, 300);
    }
  }
}

// A single triangle with winding normal +z: rays from above arrive on the front.
TEST(EmbreeCaster, FrontFollowsWindingNormal) {
  TriangleMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.triangles = {{0, 1, 2}};
  mesh.material_ids = {0};
  ASSERT_GT(mesh.cross_normal(0).z, 0);
  for (auto& caster : {make_embree_caster(mesh), make_brute_force_caster(mesh)}) {
    Hit down, up;
    ASSERT_TRUE(caster->intersect(Ray{{0.2f, 0.3f, 2}, {0, 0, -1}}, down));
    EXPECT_TRUE(down.front);
    EXPECT_FLOAT_EQ(down.t, 2.0f);
    EXPECT_NEAR(down.b1, 0.2f, 1e-6f);  // weight of vertex 1 = (1,0,0) is the x coordinate
    EXPECT_NEAR(down.b2, 0.3f, 1e-6f);
    ASSERT_TRUE(caster->intersect(Ray{{0.2f, 0.3f, -1}, {0, 0, 4}}, up));
    EXPECT_FALSE(up.front);
    EXPECT_FLOAT_EQ(up.t, 0.25f);  // t in units of |dir|
    Hit miss;
    EXPECT_FALSE(caster->intersect(Ray{{0.8f, 0.8f, 1}, {0, 0, -1}}, miss));
    EXPECT_FALSE(miss.valid());
  }
}

TEST(EmbreeCaster, NonFiniteRaysMissWithoutAborting) {
  TriangleMesh mesh = test::random_mesh(10, 3);
  auto embree = make_embree_caster(mesh);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::vector<Ray> bad = {Ray{{nan, 0, 0}, {0, 0, 1}},       Ray{{0, 0, 0}, {0, nan, 1}},
                          Ray{{inf, 0, 0}, {0, 0, 1}},       Ray{{0, 0, 0}, {0, 0, -inf}},
                          Ray{{0, 0, 0}, {0, 0, 0}},         Ray{{0, 0, 0}, {1, 0, 0}, nan},
                          Ray{{0, 0, 0}, {1, 0, 0}, 0, nan}, Ray{{1e30f, 0, 0}, {1, 0, 0}}};
  for (const Ray& ray : bad) {
    Hit hit;
    [[maybe_unused]] bool got = true, blocked = true;
    // Debug builds assert (a non-finite ray is a caller bug); release builds treat it as a miss.
    EXPECT_DEBUG_DEATH((got = embree->intersect(ray, hit), blocked = embree->occluded(ray)), "");
#ifdef NDEBUG
    EXPECT_FALSE(got);
    EXPECT_FALSE(blocked);
    EXPECT_FALSE(hit.valid());
#endif
  }
  // The caster still works afterwards.
  Hit hit;
  EXPECT_TRUE(embree->intersect(Ray{{0, 0, 0}, {0, 0, 1}}, hit));
}

TEST(EmbreeCaster, EmptyMeshNeverHits) {
  TriangleMesh mesh;
  auto embree = make_embree_caster(mesh);
  Hit hit;
  EXPECT_FALSE(embree->intersect(Ray{{0, 0, 0}, {0, 0, 1}}, hit));
  EXPECT_FALSE(embree->occluded(Ray{{0, 0, 0}, {0, 0, 1}}));
}

}  // namespace
}  // namespace metrolux
