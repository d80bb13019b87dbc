// Self-intersection: rays leaving a hit point through offset_origin never find the triangle they
// left (a planar triangle cannot be hit again by a ray leaving it), at any scene scale, including
// grazing directions; and the offset is small enough not to skip nearby geometry.
#include "random_mesh.h"

#include "metrolux/math/frame.h"
#include "metrolux/raycast/raycaster.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

struct ReintersectionCase {
  float scale;
  Vec3 offset;
};

class Reintersection : public ::testing::TestWithParam<ReintersectionCase> {};

TEST_P(Reintersection, LeavingRaysNeverHitTheirOwnTriangle) {
  const auto param = GetParam();
  TriangleMesh mesh = test::random_mesh(300, 99, param.scale, param.offset);
  float diag = bounds_of(mesh).diagonal();
  auto caster = make_embree_caster(mesh);
  Rng rng(5, 8);
  int self_hits = 0, bounces = 0, grazing = 0;
  for (int i = 0; i < 10000; ++i) {
    Vec3 org = param.offset + param.scale * Vec3{1.9f * rng.uniform() - 0.95f, 1.9f * rng.uniform() - 0.95f,
                                                 1.9f * rng.uniform() - 0.95f};
    Ray ray{org, test::uniform_sphere(rng)};
    Hit hit;
    ASSERT_TRUE(caster->intersect(ray, hit));
    // Two hit-point reconstructions a solver may use: barycentric, or along the ray.
    Vec3 p_bary = mesh.vertex(hit.prim, 0) * (1 - hit.b1 - hit.b2) + mesh.vertex(hit.prim, 1) * hit.b1 +
                  mesh.vertex(hit.prim, 2) * hit.b2;
    Vec3 p_ray = ray.org + ray.dir * hit.t;
    Vec3 ng = normalize(mesh.cross_normal(hit.prim));
    for (Vec3 p : {p_bary, p_ray}) {
      for (int k = 0; k < 4; ++k) {
        Vec3 dir;
        if (k < 2) {
          dir = test::uniform_sphere(rng);  // either side
        } else {
          // Grazing: 1e-2..1e-6 radians off the plane, on a random side.
          float elevation = std::pow(10.0f, -2.0f - 4.0f * rng.uniform());
          float phi = 2 * kPi * rng.uniform();
          Vec3 local{std::cos(phi) * std::cos(elevation), std::sin(phi) * std::cos(elevation),
                     (rng.uniform() < 0.5f ? -1.0f : 1.0f) * std::sin(elevation)};
          dir = Frame(ng).to_world(local);
          ++grazing;
        }
        Ray next{offset_origin(p, ng, dir, diag), dir};
        Hit h2;
        ++bounces;
        if (caster->intersect(next, h2) && h2.prim == hit.prim) ++self_hits;
        // The pushed origin is on the side of `dir`.
        EXPECT_GT(dot(next.org - p, ng) * dot(dir, ng), 0.0f);
      }
    }
  }
  EXPECT_EQ(self_hits, 0) << "of " << bounces << " continuation rays (" << grazing << " grazing)";
}

TEST_P(Reintersection, OffsetDoesNotSkipCloseSurfaces) {
  // Two parallel unit squares a gap of 1e-3 of the scene apart: a ray from the lower one going up
  // must hit the upper one, and going down must escape.
  const auto param = GetParam();
  TriangleMesh mesh;
  append_grid(mesh, Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, 1);
  append_grid(mesh, Vec3{0, 0, 1e-3f}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, 1);
  for (auto& v : mesh.positions) v = v * param.scale + param.offset;
  float diag = bounds_of(mesh).diagonal();
  auto caster = make_embree_caster(mesh);
  Vec3 p = param.offset + param.scale * Vec3{0.3f, 0.6f, 0};
  Vec3 ng{0, 0, 1};
  Hit hit;
  Vec3 up = normalize(Vec3{0.2f, 0.1f, 1});
  ASSERT_TRUE(caster->intersect(Ray{offset_origin(p, ng, up, diag), up}, hit));
  EXPECT_GE(hit.prim, 2u);
  EXPECT_FALSE(caster->intersect(Ray{offset_origin(p, ng, -up, diag), -up}, hit));
  // The offset itself is tiny against the scene.
  EXPECT_LT(length(offset_origin(p, ng, up, diag) - p), 1e-4f * diag + 1e-6f * max_abs_component(p));
}

const ReintersectionCase kCases[] = {{1e-3f, {}}, {1.0f, {}}, {1e3f, {}}, {1.0f, {20.0f, -30.0f, 10.0f}}};
std::string case_name(const ::testing::TestParamInfo<ReintersectionCase>& param_info) {
  const char* names[] = {"milli", "unit", "kilo", "unit_offset"};
  return names[param_info.index];
}
INSTANTIATE_TEST_SUITE_P(Scales, Reintersection, ::testing::ValuesIn(kCases), case_name);

}  // namespace
}  // namespace metrolux
