// Tessellation (longest-edge bisection) and Morton reordering: invariants that must hold for any
// correct implementation — area preserved, area bound met, count near the target, conforming
// (watertight stays watertight), no degenerate patches, materials and normals follow.
#include "metrolux/geometry/tessellate.h"
#include "metrolux/util/error.h"
#include "metrolux/util/rng.h"
#include "support/mesh_checks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>

namespace metrolux {
namespace {

// Axis-aligned box [0,sx]x[0,sy]x[0,sz], outward winding. With shared_vertices the 8 corners are
// shared by all faces; otherwise every face has its own 4 vertex copies and material id = face.
TriangleMesh box_mesh(Vec3 size, bool shared_vertices) {
  TriangleMesh m;
  auto corner = [&](int i) { return Vec3{(i & 1) ? size.x : 0, (i & 2) ? size.y : 0, (i & 4) ? size.z : 0}; };
  // Faces as corner quadruples, counter-clockwise seen from outside.
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  if (shared_vertices)
    for (int i = 0; i < 8; ++i) m.positions.push_back(corner(i));
  for (int f = 0; f < 6; ++f) {
    uint32_t v[4];
    for (int k = 0; k < 4; ++k) {
      if (shared_vertices) {
        v[k] = static_cast<uint32_t>(faces[f][k]);
      } else {
        v[k] = static_cast<uint32_t>(m.positions.size());
        m.positions.push_back(corner(faces[f][k]));
      }
    }
    m.triangles.push_back({v[0], v[1], v[2]});
    m.triangles.push_back({v[0], v[2], v[3]});
    m.material_ids.push_back(shared_vertices ? 0 : static_cast<uint32_t>(f));
    m.material_ids.push_back(shared_vertices ? 0 : static_cast<uint32_t>(f));
  }
  return m;
}

// A soup of random, unconnected triangles of widely varying size and shape (including slivers).
TriangleMesh random_soup(int count, uint64_t seed) {
  TriangleMesh m;
  Rng rng(seed);
  for (int i = 0; i < count; ++i) {
    Vec3 o{rng.uniform() * 10, rng.uniform() * 10, rng.uniform() * 10};
    float s = 0.05f + 2.0f * rng.uniform();
    Vec3 a = o, b = o + Vec3{s, 0, 0}, c = o + Vec3{s * rng.uniform(), s * (0.02f + rng.uniform()), s * rng.uniform()};
    auto base = static_cast<uint32_t>(m.positions.size());
    m.positions.insert(m.positions.end(), {a, b, c});
    m.triangles.push_back({base, base + 1, base + 2});
    m.material_ids.push_back(static_cast<uint32_t>(i % 3));
  }
  return m;
}

std::map<uint32_t, double> area_per_material(const TriangleMesh& m) {
  std::map<uint32_t, double> out;
  for (size_t t = 0; t < m.triangle_count(); ++t) out[m.material_ids[t]] += m.area(t);
  return out;
}

void expect_no_degenerate(const TriangleMesh& m) {
  size_t bad = 0;
  for (size_t t = 0; t < m.triangle_count(); ++t) bad += test::is_degenerate(m, t);
  EXPECT_EQ(bad, 0u);
}

TEST(Tessellate, MaxAreaBoundsEveryPatchAndPreservesArea) {
  for (bool shared : {true, false}) {
    TriangleMesh m = box_mesh({2, 1, 0.5f}, shared);
    double area0 = total_area(m);
    TessellationOptions opt;
    opt.max_area = 0.003;
    TessellationStats st = tessellate(m, opt);
    EXPECT_EQ(st.input_triangles, 12u);
    EXPECT_EQ(st.patches, m.triangle_count());
    // 7 m^2 / 0.003 = 2333 is a lower bound; bisection halves areas so at most ~2x that.
    EXPECT_GE(m.triangle_count(), 2334u);
    EXPECT_LE(m.triangle_count(), 2 * 2334u * 2);
    for (size_t t = 0; t < m.triangle_count(); ++t) ASSERT_LE(m.area(t), 0.003f) << t;
    EXPECT_LE(st.max_area_used, 0.003);
    EXPECT_NEAR(total_area(m), area0, 1e-5 * area0);
    expect_no_degenerate(m);
    ASSERT_EQ(m.material_ids.size(), m.triangle_count());
  }
}

TEST(Tessellate, SoupOfSliversMeetsBoundWithoutDegenerates) {
  TriangleMesh m = random_soup(300, 7);
  double area0 = total_area(m);
  auto per_mat0 = area_per_material(m);
  TessellationOptions opt;
  opt.max_area = 0.01;
  tessellate(m, opt);
  for (size_t t = 0; t < m.triangle_count(); ++t) ASSERT_LE(m.area(t), 0.01f);
  EXPECT_NEAR(total_area(m), area0, 1e-5 * area0);
  auto per_mat = area_per_material(m);
  ASSERT_EQ(per_mat.size(), per_mat0.size());
  for (auto [id, a] : per_mat0) EXPECT_NEAR(per_mat[id], a, 1e-5 * a) << "material " << id;
  expect_no_degenerate(m);
}

TEST(Tessellate, TargetCountWithinFivePercent) {
  for (long long target : {100LL, 1000LL, 7777LL, 40000LL}) {
    for (bool shared : {true, false}) {
      TriangleMesh m = box_mesh({1, 3, 2}, shared);
      double area0 = total_area(m);
      TessellationOptions opt;
      opt.target_patches = target;
      TessellationStats st = tessellate(m, opt);
      EXPECT_GE(static_cast<double>(st.patches), 0.95 * static_cast<double>(target)) << target;
      EXPECT_LE(static_cast<double>(st.patches), 1.05 * static_cast<double>(target)) << target;
      EXPECT_NEAR(total_area(m), area0, 1e-5 * area0);
      // Always splitting the largest patch keeps areas within a factor 2 of each other once
      // every original triangle has been refined (up to the LEPP closure: allow 4x).
      float lo = INFINITY, hi = 0;
      for (size_t t = 0; t < m.triangle_count(); ++t) {
        lo = std::min(lo, m.area(t));
        hi = std::max(hi, m.area(t));
      }
      if (target >= 1000) {
        EXPECT_LE(hi / lo, 4.0f) << target;
      }
      EXPECT_FLOAT_EQ(static_cast<float>(st.max_area_used), hi);
    }
  }
}

TEST(Tessellate, TargetBelowInputCountLeavesMeshAlone) {
  TriangleMesh m = random_soup(50, 3);
  TessellationOptions opt;
  opt.target_patches = 20;
  opt.morton_order = false;
  TriangleMesh before = m;
  tessellate(m, opt);
  EXPECT_EQ(m.triangles, before.triangles);
  EXPECT_EQ(m.positions.size(), before.positions.size());
}

TEST(Tessellate, ClosedCubeStaysWatertightAndOriented) {
  for (bool shared : {true, false}) {
    for (int mode = 0; mode < 2; ++mode) {
      TriangleMesh m = box_mesh({1, 1, 1}, shared);
      ASSERT_TRUE(test::edge_report(m).watertight());
      TessellationOptions opt;
      if (mode == 0)
        opt.max_area = 0.0007;
      else
        opt.target_patches = 5000;
      tessellate(m, opt);
      test::EdgeReport r = test::edge_report(m);
      EXPECT_EQ(r.boundary, 0u) << "shared=" << shared << " mode=" << mode;
      EXPECT_EQ(r.non_manifold, 0u);
      EXPECT_EQ(r.misoriented, 0u);
      // Euler characteristic of a sphere: V - E + F = 2 (with geometric vertex identity).
      std::map<std::tuple<float, float, float>, int> verts;
      for (const auto& t : m.triangles)
        for (auto v : t) verts[{m.positions[v].x, m.positions[v].y, m.positions[v].z}] = 1;
      EXPECT_EQ(static_cast<long long>(verts.size()) - static_cast<long long>(r.edges) +
                    static_cast<long long>(m.triangle_count()),
                2);
    }
  }
}

TEST(Tessellate, SharedEdgeOfDifferentSizedNeighboursIsConforming) {
  // A big and a tiny triangle sharing one edge: the big one must split it, and the tiny one has
  // to follow even though its own area is below the bound.
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0.5f, 5, 0}, {0.5f, -0.01f, 0}};
  m.triangles = {{0, 1, 2}, {1, 0, 3}};
  m.material_ids = {0, 1};
  TessellationOptions opt;
  opt.max_area = 0.01;
  tessellate(m, opt);
  test::EdgeReport r = test::edge_report(m);
  // Only the outer boundary (4 original edges, subdivided) may be open; no T-junction means
  // every boundary edge lies on one of the 4 outer edges and no interior edge is single.
  for (auto [a, b] : r.boundary_edges) {
    Vec3 mid = (a + b) * 0.5f;
    bool on_outer = false;
    const Vec3 outer[4][2] = {{{1, 0, 0}, {0.5f, 5, 0}},
                              {{0.5f, 5, 0}, {0, 0, 0}},
                              {{0, 0, 0}, {0.5f, -0.01f, 0}},
                              {{0.5f, -0.01f, 0}, {1, 0, 0}}};
    for (auto& e : outer) {
      Vec3 d = e[1] - e[0];
      float dist = length(cross(mid - e[0], d)) / length(d);
      on_outer |= dist < 1e-5f;
    }
    EXPECT_TRUE(on_outer) << "interior crack at " << mid.x << "," << mid.y;
  }
  EXPECT_EQ(r.non_manifold, 0u);
  EXPECT_EQ(r.misoriented, 0u);
}

TEST(Tessellate, MaterialAreasFollowThePatches) {
  TriangleMesh m = box_mesh({1, 2, 3}, false);
  auto per_mat0 = area_per_material(m);
  TessellationOptions opt;
  opt.target_patches = 3000;
  tessellate(m, opt);
  auto per_mat = area_per_material(m);
  ASSERT_EQ(per_mat.size(), 6u);
  for (auto [id, a] : per_mat0) EXPECT_NEAR(per_mat[id], a, 1e-5 * a) << "material " << id;
  // Every patch of face f lies in that face's plane.
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    Vec3 n = normalize(m.cross_normal(t));
    EXPECT_GT(max_abs_component(n), 0.9999f);
  }
}

TEST(Tessellate, ShadingNormalsAreInterpolatedAndUnit) {
  // A strip in the xy plane whose normals turn from n0 (x = 0) to n1 (x = 4) by 60 degrees.
  // Normalised midpoint averages of unit vectors in one plane are exact angular midpoints, so a
  // vertex at x must carry the normal at angle (x/4)*60 degrees from n0.
  const float theta = kPi / 3;
  Vec3 n0{0, 0, 1}, n1{std::sin(theta), 0, std::cos(theta)};
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {4, 0, 0}, {4, 1, 0}, {0, 1, 0}};
  m.normals = {n0, n1, n1, n0};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.material_ids = {0, 0};
  TessellationOptions opt;
  opt.max_area = 0.02;
  tessellate(m, opt);
  ASSERT_EQ(m.normals.size(), m.positions.size());
  ASSERT_GT(m.positions.size(), 100u);
  for (size_t v = 0; v < m.positions.size(); ++v) {
    Vec3 n = m.normals[v];
    EXPECT_NEAR(length(n), 1.0f, 1e-5f);
    EXPECT_NEAR(n.y, 0.0f, 1e-6f);
    float angle = std::atan2(n.x, n.z);
    EXPECT_NEAR(angle, theta * m.positions[v].x / 4, 2e-4f) << "vertex at x=" << m.positions[v].x;
  }
}

TEST(Tessellate, NoOptionsOnlyReorders) {
  TriangleMesh m = random_soup(200, 11);
  TriangleMesh before = m;
  TessellationStats st = tessellate(m, {});
  EXPECT_EQ(st.patches, 200u);
  EXPECT_EQ(m.positions, before.positions);
  auto sorted = [](std::vector<std::array<uint32_t, 3>> t) {
    std::sort(t.begin(), t.end());
    return t;
  };
  EXPECT_EQ(sorted(m.triangles), sorted(before.triangles));
  EXPECT_NE(m.triangles, before.triangles);  // 200 random triangles are not already in Morton order
}

TEST(Tessellate, RejectsInvalidOptions) {
  TriangleMesh m = box_mesh({1, 1, 1}, true);
  TessellationOptions opt;
  opt.max_area = -1;
  EXPECT_THROW(tessellate(m, opt), Error);
  opt.max_area = NAN;
  EXPECT_THROW(tessellate(m, opt), Error);
  opt = {};
  opt.target_patches = -5;
  EXPECT_THROW(tessellate(m, opt), Error);
}

double mean_consecutive_distance(const TriangleMesh& m) {
  double sum = 0;
  for (size_t t = 1; t < m.triangle_count(); ++t) sum += length(m.centroid(t) - m.centroid(t - 1));
  return sum / static_cast<double>(m.triangle_count() - 1);
}

TEST(MortonReorder, ConsecutivePatchesAreClose) {
  TriangleMesh m = box_mesh({1, 1, 1}, true);
  TessellationOptions opt;
  opt.target_patches = 20000;
  opt.morton_order = false;
  tessellate(m, opt);
  // Random order as the baseline.
  TriangleMesh shuffled = m;
  Rng rng(5);
  for (size_t i = shuffled.triangle_count() - 1; i > 0; --i) {
    size_t j = rng.uniform_int(static_cast<uint32_t>(i + 1));
    std::swap(shuffled.triangles[i], shuffled.triangles[j]);
    std::swap(shuffled.material_ids[i], shuffled.material_ids[j]);
  }
  auto before = m.triangles;
  double d_random = mean_consecutive_distance(shuffled);
  morton_reorder(shuffled);
  double d_morton = mean_consecutive_distance(shuffled);
  // Patch size is ~sqrt(6/20000) = 0.017; random pairs in a unit cube are ~0.66 apart.
  EXPECT_LT(d_morton, 0.05);
  EXPECT_LT(d_morton, 0.1 * d_random);
  // A permutation: the same triangles.
  std::sort(before.begin(), before.end());
  auto after = shuffled.triangles;
  std::sort(after.begin(), after.end());
  EXPECT_EQ(before, after);
}

TEST(MortonReorder, IsStableForEqualCodes) {
  // Triangles with identical centroids keep their relative order (and their materials).
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}};
  m.triangles = {{3, 4, 5}, {0, 1, 2}, {1, 2, 0}, {2, 0, 1}};
  m.material_ids = {9, 1, 2, 3};
  morton_reorder(m);
  EXPECT_EQ(m.material_ids, (std::vector<uint32_t>{1, 2, 3, 9}));
}

TEST(Tessellate, HundredThousandPatchesFromAFineMesh) {
  // A 25k-triangle closed grid surface tessellated to 100k patches: the count lands within 5% of
  // the target also when the input is already fine. (How long it takes is measured by
  // bench/tessellate_bench.cpp, not asserted in a unit test.)
  TriangleMesh m = box_mesh({1, 1, 1}, true);
  TessellationOptions pre;
  pre.target_patches = 25000;
  tessellate(m, pre);
  TessellationOptions opt;
  opt.target_patches = 100000;
  TessellationStats st = tessellate(m, opt);
  EXPECT_NEAR(static_cast<double>(st.patches), 1e5, 5e3);
  EXPECT_EQ(st.patches, m.triangle_count());
}

}  // namespace
}  // namespace metrolux

namespace metrolux {
namespace {

// refine_triangles: every piece of a marked triangle ends at most area_fraction of its area,
// the mesh stays watertight and consistently oriented (conforming), area is preserved, and
// unmarked triangles are split only where the longest-edge paths of marked ones pass.
TEST(RefineTriangles, MarkedPiecesReachTheFractionAndTheMeshStaysConforming) {
  for (bool shared : {true, false}) {
    TriangleMesh m = box_mesh({1, 1, 1}, shared);
    TessellationOptions opt;
    opt.target_patches = 600;
    opt.morton_order = false;
    tessellate(m, opt);
    const TriangleMesh before = m;
    const std::vector<uint32_t> marked = {3, 50, 51, 200, 401};
    const size_t added = refine_triangles(m, marked, 1.0 / 16);
    EXPECT_EQ(m.triangle_count(), before.triangle_count() + added);
    EXPECT_NEAR(total_area(m), total_area(before), 1e-5 * total_area(before));
    test::EdgeReport r = test::edge_report(m);
    EXPECT_TRUE(r.watertight()) << "shared=" << shared;
    EXPECT_TRUE(r.consistently_oriented()) << "shared=" << shared;
    // Every new triangle lies in one old triangle; the pieces of a marked one are small.
    size_t small_pieces = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      Vec3 c = m.centroid(t);
      for (uint32_t k : marked) {
        Vec3 a = before.vertex(k, 0), b = before.vertex(k, 1), d = before.vertex(k, 2);
        Vec3 n = cross(b - a, d - a);
        float n2 = dot(n, n);
        if (std::abs(dot(c - a, n)) > 1e-5f * std::sqrt(n2)) continue;
        float u = dot(cross(d - b, c - b), n) / n2, v = dot(cross(a - d, c - d), n) / n2;
        if (u < -1e-5f || v < -1e-5f || 1 - u - v < -1e-5f) continue;
        EXPECT_LE(m.area(t), before.area(k) / 16 * 1.0001f) << "piece " << t << " of marked " << k;
        ++small_pieces;
      }
    }
    EXPECT_GE(small_pieces, 16 * marked.size());
    // Local: the marked triangles and a graded zone around each (about 60 triangles each here),
    // far from the 15 x 600 of refining everything to the same size.
    EXPECT_LT(added, 100 * marked.size());
    EXPECT_EQ(refine_triangles(m, {}, 0.25), 0u);
    EXPECT_THROW(refine_triangles(m, {0}, 1.5), Error);
    EXPECT_THROW(refine_triangles(m, {uint32_t(m.triangle_count())}, 0.25), Error);
  }
}

}  // namespace
}  // namespace metrolux
