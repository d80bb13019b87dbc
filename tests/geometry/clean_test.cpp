// clean_mesh: drops non-finite and degenerate triangles, counts each kind, compacts vertices,
// and refuses a mesh with nothing left.
#include "metrolux/geometry/tessellate.h"
#include "metrolux/util/error.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

TEST(CleanMesh, DropsAndCountsBadTriangles) {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {NAN, 0, 0}, {2, 0, 0}, {INFINITY, 1, 1}, {7, 7, 7}};
  m.triangles = {
      {0, 1, 2},   // good
      {0, 1, 3},   // NaN vertex
      {0, 1, 4},   // collinear: zero area
      {0, 0, 2},   // repeated index
      {2, 5, 1},   // inf vertex
      {0, 1, 99},  // index out of range
      {2, 1, 0},   // good (other side)
  };
  m.material_ids = {10, 11, 12, 13, 14, 15, 16};
  CleanStats st = clean_mesh(m, "test mesh");
  EXPECT_EQ(st.dropped_nonfinite, 3u);
  EXPECT_EQ(st.dropped_degenerate, 2u);
  EXPECT_EQ(st.dropped(), 5u);
  ASSERT_EQ(m.triangle_count(), 2u);
  EXPECT_EQ(m.material_ids, (std::vector<uint32_t>{10, 16}));
  // Unused vertices (NaN, inf, the collinear one, the stray one) are gone.
  EXPECT_EQ(m.vertex_count(), 3u);
  for (auto p : m.positions) EXPECT_TRUE(is_finite(p));
  EXPECT_FLOAT_EQ(m.area(0), 0.5f);
}

TEST(CleanMesh, KeepsAGoodMeshUnchanged) {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  m.normals = {{0, 0, 2}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {1, 3, 2}};
  m.material_ids = {0, 1};
  CleanStats st = clean_mesh(m, "good");
  EXPECT_EQ(st.dropped(), 0u);
  EXPECT_EQ(m.triangle_count(), 2u);
  EXPECT_EQ(m.vertex_count(), 4u);
  ASSERT_EQ(m.normals.size(), 4u);
  EXPECT_FLOAT_EQ(length(m.normals[0]), 1.0f);  // normals come out unit
}

TEST(DropDuplicateTriangles, DropsRepeatsOfTheSamePositionsAndMaterialOnly) {
  TriangleMesh m;
  // Vertex 4 is a separate copy of vertex 1's position (OBJ corners): still the same triangle.
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}};
  m.triangles = {
      {0, 1, 2},  // kept
      {2, 0, 1},  // same corners rotated: dropped
      {0, 2, 4},  // reversed winding through the copy: dropped
      {0, 1, 2},  // same corners, another material: kept (a two-coloured panel)
      {1, 3, 2},  // another triangle: kept
  };
  m.material_ids = {0, 0, 0, 1, 0};
  EXPECT_EQ(drop_duplicate_triangles(m), 2u);
  ASSERT_EQ(m.triangle_count(), 3u);
  EXPECT_EQ(m.material_ids, (std::vector<uint32_t>{0, 1, 0}));
  EXPECT_EQ(m.triangles[2], (std::array<uint32_t, 3>{1, 3, 2}));
  EXPECT_EQ(drop_duplicate_triangles(m), 0u);
}

TEST(CleanMesh, ThrowsNamingTheSourceWhenNothingRemains) {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  m.triangles = {{0, 1, 2}};
  try {
    clean_mesh(m, "flat.obj");
    FAIL() << "expected metrolux::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("flat.obj"), std::string::npos) << e.what();
  }
  TriangleMesh empty;
  EXPECT_THROW(clean_mesh(empty, "empty.obj"), Error);
}

}  // namespace
}  // namespace metrolux
