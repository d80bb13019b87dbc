// The solver's visibility convention (raycaster.h: Ray::skip, surface_tnear; docs/DESIGN.md §6.5):
// a ray leaving a surface point y on triangle j toward w finds x on triangle i exactly when the
// ray from x back toward y finds j, which the gathering density assumes. On random meshes of
// intersecting triangles (many creases), at several scales, from points on the triangles in
// random and grazing directions: the ray never finds its own triangle, and the reverse ray finds
// the source triangle. With offset_origin (the pushed origin the solver used before) the same
// check fails on 33 of 16,140 hits (0.2%; this convention: at most 3).
#include "random_mesh.h"

#include "metrolux/raycast/raycaster.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

struct Counts {
  int rays = 0, hits = 0, self = 0, asymmetric = 0;
};

// `pushed`: the old convention (origin pushed off by offset_origin, nothing skipped).
Counts reverse_ray_check(float scale, Vec3 offset, bool pushed) {
  TriangleMesh mesh = test::random_mesh(300, 17, scale, offset);
  const float diag = bounds_of(mesh).diagonal();
  auto caster = make_embree_caster(mesh);
  auto leave = [&](Vec3 p, uint32_t tri, Vec3 dir) {
    Ray ray{p, dir};
    if (pushed) {
      ray.org = offset_origin(p, normalize(mesh.cross_normal(tri)), dir, diag);
    } else {
      ray.tnear = surface_tnear(p);
      ray.skip = tri;
    }
    return ray;
  };
  Rng rng(3, 4);
  Counts c;
  for (int k = 0; k < 20000; ++k) {
    const auto tri = static_cast<uint32_t>(rng.uniform() * static_cast<float>(mesh.triangle_count())) %
                     static_cast<uint32_t>(mesh.triangle_count());
    float b1 = rng.uniform(), b2 = rng.uniform();
    if (b1 + b2 > 1) b1 = 1 - b1, b2 = 1 - b2;
    const Vec3 y = mesh.vertex(tri, 0) * (1 - b1 - b2) + mesh.vertex(tri, 1) * b1 + mesh.vertex(tri, 2) * b2;
    const Vec3 dir = test::uniform_sphere(rng);
    Hit hit;
    ++c.rays;
    if (!caster->intersect(leave(y, tri, dir), hit)) continue;
    ++c.hits;
    if (hit.prim == tri) {
      ++c.self;
      continue;
    }
    const Vec3 x = mesh.vertex(hit.prim, 0) * (1 - hit.b1 - hit.b2) + mesh.vertex(hit.prim, 1) * hit.b1 +
                   mesh.vertex(hit.prim, 2) * hit.b2;
    const Vec3 back = normalize(y - x);
    Hit h2;
    if (!is_finite(back) || !caster->intersect(leave(x, hit.prim, back), h2) || h2.prim != tri) ++c.asymmetric;
  }
  return c;
}

TEST(SymmetricVisibility, TheReverseRayFindsTheSource) {
  for (float scale : {1e-3f, 1.0f, 1e3f}) {
    for (Vec3 offset : {Vec3{}, Vec3{20.0f, -30.0f, 10.0f} * scale}) {
      const Counts c = reverse_ray_check(scale, offset, false);
      EXPECT_GT(c.hits, c.rays / 4);
      EXPECT_EQ(c.self, 0) << "scale " << scale;
      ::testing::Test::RecordProperty("asym_" + std::to_string(scale) + "_" + std::to_string(offset.x),
                                      std::to_string(c.asymmetric) + "/" + std::to_string(c.hits));
      EXPECT_LE(c.asymmetric, c.hits / 2000) << "scale " << scale << ": " << c.asymmetric << " of " << c.hits;
    }
  }
}

TEST(SymmetricVisibility, PushedOriginsAreNotSymmetric) {
  // The check can fail: the old convention breaks it.
  const Counts c = reverse_ray_check(1.0f, Vec3{}, true);
  EXPECT_GT(c.asymmetric, c.hits / 2000) << c.asymmetric << " of " << c.hits;
  ::testing::Test::RecordProperty("asymmetric_pushed", c.asymmetric);
}

}  // namespace
}  // namespace metrolux
