// The vertex-splitting and averaging rules of render/vertex_radiance.h, and the bake built on
// them (io/bake.h), on meshes whose answers are known by construction.
#include "metrolux/io/bake.h"
#include "metrolux/render/vertex_radiance.h"
#include "metrolux/util/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace metrolux {
namespace {

// Two triangles sharing the edge (0,0,0)-(1,0,0) (vertices 0 and 1): the first in the z = 0
// plane, the second folded up about that edge by `fold_deg` degrees (0: coplanar square half).
TriangleMesh folded_pair(float fold_deg, uint32_t material_b = 0) {
  TriangleMesh m;
  float a = fold_deg * kPi / 180.0f;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -std::cos(a), std::sin(a)}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}};
  m.material_ids = {0, material_b};
  return m;
}

TEST(VertexRadiance, SmoothFoldSharesTheEdgeVertices) {
  auto m = folded_pair(20.0f);  // normals 20 degrees apart: below the 30 degree crease
  auto s = build_smooth_vertices(m);
  EXPECT_EQ(s.vertex_count(), 4u);
  // Equal areas: the shared vertices get the plain mean of the two triangle values.
  auto v = average_to_vertices(m, s, {Rgb{1.0f}, Rgb{3.0f}});
  EXPECT_FLOAT_EQ(v[s.corners[0][0]].r, 2.0f);
  EXPECT_FLOAT_EQ(v[s.corners[0][1]].r, 2.0f);
  EXPECT_FLOAT_EQ(v[s.corners[0][2]].r, 1.0f);  // not shared: its own triangle's value
  EXPECT_FLOAT_EQ(v[s.corners[1][2]].r, 3.0f);
}

TEST(VertexRadiance, SharpEdgeSplits) {
  for (float fold : {45.0f, 90.0f, 180.0f}) {
    auto m = folded_pair(fold);
    auto s = build_smooth_vertices(m);
    EXPECT_EQ(s.vertex_count(), 6u) << fold;
    auto v = average_to_vertices(m, s, {Rgb{1.0f}, Rgb{3.0f}});
    for (int c = 0; c < 3; ++c) {
      EXPECT_FLOAT_EQ(v[s.corners[0][c]].r, 1.0f);  // no bleeding across the crease
      EXPECT_FLOAT_EQ(v[s.corners[1][c]].r, 3.0f);
    }
  }
}

TEST(VertexRadiance, MaterialBoundarySplitsEvenWhenFlat) {
  auto m = folded_pair(0.0f, /*material_b=*/1);
  EXPECT_EQ(build_smooth_vertices(m).vertex_count(), 6u);
  EXPECT_EQ(build_smooth_vertices(folded_pair(0.0f, 0)).vertex_count(), 4u);
}

TEST(VertexRadiance, FlippedWindingSplits) {
  auto m = folded_pair(0.0f);
  m.triangles[1] = {0, 1, 3};  // same plane, opposite normal
  EXPECT_EQ(build_smooth_vertices(m).vertex_count(), 6u);
}

TEST(VertexRadiance, DuplicatedPositionsAreWelded) {
  auto m = folded_pair(0.0f);
  // Per-face vertices: the second triangle gets its own copies of the shared positions.
  m.positions.push_back(m.positions[1]);
  m.positions.push_back(m.positions[0]);
  m.triangles[1] = {4, 5, 3};
  auto s = build_smooth_vertices(m);
  EXPECT_EQ(s.vertex_count(), 4u);
  EXPECT_EQ(s.corners[0][0], s.corners[1][1]);
}

TEST(VertexRadiance, AreaWeighting) {
  // Shared vertex 0 of a small (area 0.5) and a big (area 2) coplanar triangle with a shared edge.
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -4, 0}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}};
  m.material_ids = {0, 0};
  auto s = build_smooth_vertices(m);
  auto v = average_to_vertices(m, s, {Rgb{1.0f}, Rgb{6.0f}});
  EXPECT_NEAR(v[s.corners[0][0]].r, (0.5 * 1 + 2 * 6) / 2.5, 1e-5);
}

TEST(VertexRadiance, SmoothCylinderSharesEverything) {
  // A 32-sided open cylinder: neighbours differ by 11.25 degrees, so no vertex splits.
  TriangleMesh m;
  const int n = 32;
  for (int i = 0; i < n; ++i) {
    float a = 2 * kPi * i / n;
    m.positions.push_back({std::cos(a), std::sin(a), 0});
    m.positions.push_back({std::cos(a), std::sin(a), 1});
  }
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t j = (i + 1) % n;
    m.triangles.push_back({2 * i, 2 * j, 2 * j + 1});
    m.triangles.push_back({2 * i, 2 * j + 1, 2 * i + 1});
    m.material_ids.insert(m.material_ids.end(), {0, 0});
  }
  auto s = build_smooth_vertices(m);
  EXPECT_EQ(s.vertex_count(), m.positions.size());
  // Constant values stay constant; interpolation reproduces them.
  auto vr = make_vertex_radiance(m, std::vector<Rgb>(m.triangle_count(), Rgb{0.7f}),
                                 std::vector<Rgb>(m.triangle_count(), Rgb{0.0f}));
  EXPECT_NEAR(vr.at(5, true, 0.3f, 0.2f).g, 0.7f, 1e-6);
  EXPECT_EQ(vr.at(5, false, 0.3f, 0.2f).g, 0.0f);
}

// --- Bake side selection ---------------------------------------------------------------------

TEST(Bake, SidesAreWrittenByWhereTheLightIs) {
  auto m = folded_pair(90.0f);
  const Rgb lit{0.5f}, dark{0.0f};
  auto front_only = make_bake_mesh(m, {lit, lit}, {dark, dark});
  EXPECT_EQ(front_only.triangles.size(), 2u);
  EXPECT_EQ(front_only.front_faces, 2u);
  auto back_only = make_bake_mesh(m, {dark, dark}, {lit, lit});
  ASSERT_EQ(back_only.triangles.size(), 2u);
  EXPECT_EQ(back_only.back_faces, 2u);
  // The back copy has reversed winding: its normal is the opposite of the patch's.
  const auto& t = back_only.triangles[0];
  Vec3 n = cross(back_only.positions[t[1]] - back_only.positions[t[0]], back_only.positions[t[2]] - back_only.positions[t[0]]);
  EXPECT_LT(dot(n, m.cross_normal(0)), 0.0f);
  auto both = make_bake_mesh(m, {lit, lit}, {lit, dark});
  EXPECT_EQ(both.triangles.size(), 3u);
  auto none = make_bake_mesh(m, {dark, dark}, {dark, dark});
  EXPECT_EQ(none.triangles.size(), 2u);
  EXPECT_EQ(none.dark_faces, 2u);
}

TEST(Bake, ExposureScalesColours) {
  auto m = folded_pair(0.0f);
  BakeOptions o;
  o.exposure_stops = 1.0f;
  auto b = make_bake_mesh(m, {Rgb{0.25f}, Rgb{0.25f}}, {Rgb{0.0f}, Rgb{0.0f}}, o);
  for (const Rgb& c : b.colors) EXPECT_FLOAT_EQ(c.r, 0.5f);
  EXPECT_FLOAT_EQ(b.radiance_scale, 2.0f);
}

TEST(Bake, FormatByExtension) {
  EXPECT_EQ(bake_format_of("a/b.PLY"), BakeFormat::ply);
  EXPECT_EQ(bake_format_of("x.gltf"), BakeFormat::gltf);
  EXPECT_EQ(bake_format_of("x.glb"), BakeFormat::glb);
  EXPECT_THROW(bake_format_of("x.stl"), Error);
  EXPECT_THROW(bake_format_of("noext"), Error);
}

}  // namespace
}  // namespace metrolux
