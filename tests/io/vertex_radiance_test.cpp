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

// --- The bake --------------------------------------------------------------------------------

std::vector<Material> two_materials() {
  Material a, b;
  a.name = "white";
  b.name = "";  // unnamed: the group is named after its id
  return {a, b};
}

// Both sides of every patch are written whatever the light: the triangles and vertices are the
// same for front-lit, back-lit and dark patches (a bake's topology never depends on the solve).
TEST(Bake, TopologyDoesNotDependOnTheLight) {
  auto m = folded_pair(90.0f);
  const auto mats = two_materials();
  const Rgb lit{0.5f}, dark{0.0f};
  auto front_only = make_bake_mesh(m, mats, {lit, lit}, {dark, dark});
  auto back_only = make_bake_mesh(m, mats, {dark, dark}, {lit, Rgb{3.0f}});
  auto none = make_bake_mesh(m, mats, {dark, dark}, {dark, dark});
  ASSERT_EQ(front_only.groups.size(), 1u);
  for (const auto* b : {&back_only, &none}) {
    ASSERT_EQ(b->groups.size(), 1u);
    EXPECT_EQ(b->groups[0].triangles, front_only.groups[0].triangles);
    EXPECT_EQ(b->groups[0].positions.size(), front_only.groups[0].positions.size());
  }
  const BakeGroup& g = back_only.groups[0];
  ASSERT_EQ(g.triangles.size(), 4u);  // 2 patches x 2 sides
  // Even copies are the front sides (mesh winding), odd copies the back sides (reversed winding).
  for (size_t k = 0; k < 4; ++k) {
    const auto& t = g.triangles[k];
    const Vec3 n = cross(g.positions[t[1]] - g.positions[t[0]], g.positions[t[2]] - g.positions[t[0]]);
    const float along = dot(n, m.cross_normal(k / 2));
    if (k % 2 == 0)
      EXPECT_GT(along, 0.0f) << k;
    else
      EXPECT_LT(along, 0.0f) << k;
    // The vertex normals are unit and point to the side's hemisphere.
    for (uint32_t v : t) {
      EXPECT_NEAR(length(g.normals[v]), 1.0f, 1e-6f);
      EXPECT_GT(dot(g.normals[v], n), 0.0f);
    }
  }
  // The back-side colours carry the back light; the front copies are black.
  EXPECT_EQ(g.radiance[g.triangles[0][0]].g, 0.0f);
  EXPECT_GT(g.radiance[g.triangles[1][0]].g, 0.0f);
}

// COLOR_0 is clamp(radiance * 2^exposure, 0, 1); _RADIANCE keeps the HDR value unscaled.
TEST(Bake, ColoursAreExposedAndClampedRadianceIsNot) {
  auto m = folded_pair(0.0f);
  BakeOptions o;
  o.exposure_stops = 1.0f;
  auto b = make_bake_mesh(m, two_materials(), {Rgb{0.25f}, Rgb{0.25f}}, {Rgb{4.0f}, Rgb{4.0f}}, o);
  ASSERT_EQ(b.groups.size(), 1u);
  const BakeGroup& g = b.groups[0];
  for (size_t k = 0; k < g.triangles.size(); ++k)
    for (uint32_t v : g.triangles[k]) {
      const bool front = k % 2 == 0;
      EXPECT_FLOAT_EQ(g.radiance[v].r, front ? 0.25f : 4.0f);
      EXPECT_FLOAT_EQ(g.colors[v].r, front ? 0.5f : 1.0f);
    }
  EXPECT_FLOAT_EQ(b.radiance_scale, 2.0f);
  EXPECT_EQ(b.clipped_vertices, g.positions.size() / 2);  // the back side's vertices
}

// One group per material, named after it, in material order; --scale multiplies the positions.
TEST(Bake, GroupsByMaterialAndScalesToMetres) {
  auto m = folded_pair(90.0f, 1);
  BakeOptions o;
  o.metres_per_unit = 0.01f;
  auto b = make_bake_mesh(m, two_materials(), {Rgb{1.0f}, Rgb{1.0f}}, {Rgb{0.0f}, Rgb{0.0f}}, o);
  ASSERT_EQ(b.groups.size(), 2u);
  EXPECT_EQ(b.groups[0].name, "white");
  EXPECT_EQ(b.groups[1].name, "material_1");
  EXPECT_EQ(b.groups[1].material_id, 1u);
  EXPECT_EQ(b.triangle_count(), 4u);
  float largest = 0;
  for (const auto& g : b.groups)
    for (Vec3 p : g.positions) largest = std::max(largest, max_abs_component(p));
  EXPECT_FLOAT_EQ(largest, 0.01f);
  // Excluded materials (the sky) are left out.
  o.exclude_materials = {1};
  auto without = make_bake_mesh(m, two_materials(), {Rgb{1.0f}, Rgb{1.0f}}, {Rgb{0.0f}, Rgb{0.0f}}, o);
  ASSERT_EQ(without.groups.size(), 1u);
  EXPECT_EQ(without.groups[0].name, "white");
  EXPECT_EQ(without.triangle_count(), 2u);
  o.metres_per_unit = 0.0f;
  EXPECT_THROW(make_bake_mesh(m, two_materials(), {Rgb{1.0f}, Rgb{1.0f}}, {Rgb{0.0f}, Rgb{0.0f}}, o), Error);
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
