// Built-in scenes: each one is checked against what it is meant to be (closed or open where it
// should be, normals facing the right way, emitters and cameras as specified), with expected
// values derived from the published data or the construction, not from the code's output.
#include "metrolux/geometry/tessellate.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/util/error.h"
#include "support/mesh_checks.h"

#include <gtest/gtest.h>

#include <set>

namespace metrolux {
namespace {

Vec3 unit_normal(const TriangleMesh& m, size_t t) { return normalize(m.cross_normal(t)); }

// Signed volume enclosed by a closed mesh: positive if the winding normals point outward.
double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (size_t t = 0; t < m.triangle_count(); ++t) v += dot(m.vertex(t, 0), cross(m.vertex(t, 1), m.vertex(t, 2))) / 6.0;
  return v;
}

TriangleMesh subset(const Scene& s, const std::set<std::string>& materials) {
  TriangleMesh out;
  out.positions = s.mesh.positions;
  for (size_t t = 0; t < s.mesh.triangle_count(); ++t)
    if (materials.count(s.material_of(t).name)) {
      out.triangles.push_back(s.mesh.triangles[t]);
      out.material_ids.push_back(s.mesh.material_ids[t]);
    }
  return out;
}

TEST(Builtin, NamesAndUnknownName) {
  auto names = builtin_scene_names();
  for (const char* n : {"cornell", "room", "furnace", "furnace_lshape", "furnace_sphere"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
    EXPECT_TRUE(is_builtin_scene(n));
  }
  EXPECT_EQ(names.front(), "cornell");  // the default comes first
  EXPECT_FALSE(is_builtin_scene("cornel"));
  try {
    make_builtin_scene("cornel");
    FAIL() << "expected metrolux::Error";
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("cornel"), std::string::npos);
    for (const auto& n : names) EXPECT_NE(msg.find(n), std::string::npos) << msg;
  }
}

TEST(Builtin, EverySceneIsCleanAndConsistent) {
  for (const auto& name : builtin_scene_names()) {
    SCOPED_TRACE(name);
    Scene s = make_builtin_scene(name);
    EXPECT_EQ(s.name, name);
    EXPECT_TRUE(s.has_camera);
    ASSERT_EQ(s.mesh.material_ids.size(), s.mesh.triangle_count());
    for (auto id : s.mesh.material_ids) ASSERT_LT(id, s.materials.size());
    for (auto m : s.materials) EXPECT_FALSE(enforce_energy_conservation(m, name)) << m.name;
    size_t before = s.mesh.triangle_count();
    CleanStats st = clean_mesh(s.mesh, name);
    EXPECT_EQ(st.dropped(), 0u);
    EXPECT_EQ(s.mesh.triangle_count(), before);
    if (s.mesh.has_normals()) {
      // Shading normals are unit and on the winding side of their triangles.
      for (size_t t = 0; t < s.mesh.triangle_count(); ++t)
        for (int c = 0; c < 3; ++c) {
          Vec3 n = s.mesh.normals[s.mesh.triangles[t][c]];
          ASSERT_NEAR(length(n), 1.0f, 1e-4f);
          ASSERT_GT(dot(n, unit_normal(s.mesh, t)), 0.5f) << "triangle " << t;
        }
    }
    test::EdgeReport r = test::edge_report(s.mesh);
    EXPECT_EQ(r.non_manifold, 0u);
    EXPECT_EQ(r.misoriented, 0u);
  }
}

// ----- Cornell box ----------------------------------------------------------------------------

TEST(BuiltinCornell, CameraAsPublished) {
  Scene s = make_builtin_scene("cornell");
  EXPECT_EQ(s.camera.eye, (Vec3{278, 273, -800}));
  Vec3 forward = normalize(s.camera.target - s.camera.eye);
  EXPECT_NEAR(forward.z, 1.0f, 1e-6f);
  EXPECT_EQ(s.camera.up, (Vec3{0, 1, 0}));
  // 35 mm lens on 25 mm film: 2 atan(12.5 / 35) = 39.3077 degrees.
  EXPECT_NEAR(s.camera.fov_y_deg, 39.3077f, 1e-3f);
  EXPECT_EQ(s.camera.width, 512);
  EXPECT_EQ(s.camera.height, 512);
  // Red wall (x ~ 556) on the left of the image, green (x = 0) on the right.
  Vec3 right = s.camera.ray_direction(511, 256);
  EXPECT_LT(right.x, 0.0f);
}

TEST(BuiltinCornell, GeometryMatchesTheMeasurements) {
  Scene s = make_builtin_scene("cornell");
  SceneSummary sum = summarize(s);
  EXPECT_FLOAT_EQ(sum.bounds.lo.x, 0);
  EXPECT_FLOAT_EQ(sum.bounds.hi.x, 556);
  EXPECT_FLOAT_EQ(sum.bounds.hi.y, 548.8f);
  EXPECT_FLOAT_EQ(sum.bounds.hi.z, 559.2f);
  // 5 walls + light + 2 x (top + 4 sides) quads.
  EXPECT_EQ(s.mesh.triangle_count(), 2u * (5 + 1 + 10));
  // Light: the 130 x 105 mm quad 343..213 x 227..332 at y = 548.7, emitting downwards.
  double light_area = 0;
  for (size_t t = 0; t < s.mesh.triangle_count(); ++t) {
    if (!s.material_of(t).is_emissive()) continue;
    light_area += s.mesh.area(t);
    Vec3 n = unit_normal(s.mesh, t);
    EXPECT_NEAR(n.y, -1.0f, 1e-6f);
    for (int c = 0; c < 3; ++c) {
      Vec3 p = s.mesh.vertex(t, c);
      EXPECT_FLOAT_EQ(p.y, 548.7f);
      EXPECT_TRUE(p.x == 213 || p.x == 343);
      EXPECT_TRUE(p.z == 227 || p.z == 332);
    }
  }
  EXPECT_NEAR(light_area, 130.0 * 105.0, 1e-3);
  EXPECT_EQ(sum.emissive_triangles, 2u);
  const Rgb Le{17, 12, 4};
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum.emitted_power[c], kPi * 13650.0 * Le[c], 1e-4 * kPi * 13650 * Le[c]);
}

TEST(BuiltinCornell, WallsFaceInwardBlocksOutward) {
  Scene s = make_builtin_scene("cornell");
  const Vec3 box_center{278, 274.4f, 279.6f};
  const Vec3 short_center{186, 82.5f, 168.5f}, tall_center{368.5f, 165, 351.5f};
  int walls = 0, blocks = 0;
  for (size_t t = 0; t < s.mesh.triangle_count(); ++t) {
    if (s.material_of(t).is_emissive()) continue;
    Vec3 c = s.mesh.centroid(t), n = unit_normal(s.mesh, t);
    Bounds b = bounds_of(s.mesh);
    bool on_wall = c.x < 10 || c.x > b.hi.x - 10 || c.y < 1 || c.y > 548 || c.z > 549;
    if (on_wall) {
      ++walls;
      EXPECT_GT(dot(n, box_center - c), 0.0f) << "wall triangle " << t << " faces out of the box";
      const std::string& m = s.material_of(t).name;
      if (c.x < 10) {
        EXPECT_EQ(m, "green");
      }
      if (c.x > 540) {
        EXPECT_EQ(m, "red");
      }
    } else {
      ++blocks;
      Vec3 bc = length(c - short_center) < length(c - tall_center) ? short_center : tall_center;
      EXPECT_GT(dot(n, c - bc), 0.0f) << "block triangle " << t << " faces into its block";
    }
  }
  EXPECT_EQ(walls, 10);
  EXPECT_EQ(blocks, 20);
}

TEST(BuiltinCornell, OpenOnlyAtTheFrontLightAndBlockFeet) {
  Scene s = make_builtin_scene("cornell");
  test::EdgeReport r = test::edge_report(s.mesh);
  // Front opening (4 edges at z = 0), light rim (4) and the feet of both blocks (4 + 4).
  EXPECT_EQ(r.boundary, 16u);
  for (auto [a, b] : r.boundary_edges) {
    bool front = a.z == 0 && b.z == 0;
    bool light = a.y == 548.7f && b.y == 548.7f;
    bool feet = a.y == 0 && b.y == 0 && a.z > 0 && b.z > 0 && a.x > 0 && b.x > 0;
    EXPECT_TRUE(front || light || feet) << a.x << "," << a.y << "," << a.z << " - " << b.x << "," << b.y << "," << b.z;
  }
  // The five walls alone form a box open at the front (4 rim edges).
  TriangleMesh walls = subset(s, {"red", "green", "white"});
  EXPECT_EQ(test::edge_report(walls).non_manifold, 0u);
}

TEST(BuiltinCornell, TessellationKeepsItConforming) {
  Scene s = make_builtin_scene("cornell");
  TessellationOptions opt;
  opt.target_patches = 5000;
  tessellate(s.mesh, opt);
  test::EdgeReport r = test::edge_report(s.mesh);
  EXPECT_EQ(r.non_manifold, 0u);
  EXPECT_EQ(r.misoriented, 0u);
  // Cracks would show up as boundary edges inside a wall; only the original rims may be open.
  for (auto [a, b] : r.boundary_edges) {
    bool front = a.z == 0 && b.z == 0;
    bool light = a.y == 548.7f && b.y == 548.7f;
    bool feet = a.y == 0 && b.y == 0 && a.z > 0 && b.z > 0 && a.x > 0 && b.x > 0;
    ASSERT_TRUE(front || light || feet) << a.x << "," << a.y << "," << a.z << " - " << b.x << "," << b.y << "," << b.z;
  }
}

// ----- Room -----------------------------------------------------------------------------------

TEST(BuiltinRoom, PatchCountAndClosure) {
  Scene s = make_builtin_scene("room");
  EXPECT_GE(s.mesh.triangle_count(), 20000u);
  EXPECT_LE(s.mesh.triangle_count(), 25000u);
  // The room's own surfaces are closed and face inward: no light escapes.
  TriangleMesh shell = subset(s, {"wall", "floor", "ceiling", "back_wall", "light"});
  test::EdgeReport shell_edges = test::edge_report(shell);
  EXPECT_TRUE(shell_edges.watertight());
  EXPECT_TRUE(shell_edges.consistently_oriented());
  EXPECT_NEAR(signed_volume(shell), -10.0 * 3.0 * 8.0, 1e-3);
  // The statue is a closed surface of small patches with albedo 0.8.
  TriangleMesh statue = subset(s, {"statue"});
  EXPECT_TRUE(test::edge_report(statue).watertight());
  EXPECT_GT(signed_volume(statue), 0.0);
  EXPECT_GE(statue.triangle_count(), 15000u);
  EXPECT_LT(total_area(statue) / static_cast<double>(statue.triangle_count()), 1e-3);
  // Everything else ends on the floor or the ceiling (column ends, pedestal foot).
  for (auto [a, b] : test::edge_report(s.mesh).boundary_edges)
    EXPECT_TRUE((a.y == 0 && b.y == 0) || (a.y == 3 && b.y == 3)) << a.x << "," << a.y << "," << a.z;
  // Inside the room.
  Bounds bb = bounds_of(s.mesh);
  EXPECT_EQ(bb.lo.x, 0);
  EXPECT_EQ(bb.hi.x, 10);
  EXPECT_EQ(bb.hi.y, 3);
  EXPECT_EQ(bb.hi.z, 8);
}

TEST(BuiltinRoom, ShellStaysClosedWhenTessellated) {
  Scene s = make_builtin_scene("room");
  TessellationOptions opt;
  opt.target_patches = 40000;
  tessellate(s.mesh, opt);
  EXPECT_NEAR(static_cast<double>(s.mesh.triangle_count()), 40000.0, 2000.0);
  TriangleMesh shell = subset(s, {"wall", "floor", "ceiling", "back_wall", "light"});
  EXPECT_TRUE(test::edge_report(shell).watertight());
  EXPECT_NEAR(signed_volume(shell), -240.0, 1e-2);
}

TEST(BuiltinRoom, LightIsOutOfViewAndGlossyFloor) {
  Scene s = make_builtin_scene("room");
  Vec3 eye = s.camera.eye, forward = normalize(s.camera.target - eye);
  double light_area = 0;
  bool glossy = false;
  for (size_t t = 0; t < s.mesh.triangle_count(); ++t) {
    const Material& m = s.material_of(t);
    glossy |= m.is_glossy();
    if (!m.is_emissive()) continue;
    light_area += s.mesh.area(t);
    EXPECT_NEAR(unit_normal(s.mesh, t).y, -1.0f, 1e-6f);  // facing down
    for (int c = 0; c < 3; ++c) {
      Vec3 p = s.mesh.vertex(t, c);
      EXPECT_LE(dot(p - eye, forward), 0.0f) << "light in front of the camera";
      Vec3 mirrored{p.x, -p.y, p.z};  // its image in the glossy floor
      EXPECT_LE(dot(mirrored - eye, forward), 0.0f) << "light's floor reflection in front of the camera";
    }
  }
  EXPECT_NEAR(light_area, 2.0, 1e-5);
  EXPECT_TRUE(glossy);
  // The statue (centre ~ (5, 1.5, 5)) is in front of the camera, near the view axis.
  Vec3 to_statue = normalize(Vec3{5, 1.5f, 5} - eye);
  EXPECT_GT(dot(to_statue, forward), std::cos(10.0f * kPi / 180));
  // Eye inside the room.
  EXPECT_GT(eye.x, 0);
  EXPECT_LT(eye.x, 10);
  EXPECT_GT(eye.y, 0);
  EXPECT_LT(eye.y, 3);
  EXPECT_GT(eye.z, 0);
  EXPECT_LT(eye.z, 8);
}

// ----- Furnaces -------------------------------------------------------------------------------

void expect_closed_inward(const Scene& s, double volume) {
  test::EdgeReport r = test::edge_report(s.mesh);
  EXPECT_TRUE(r.watertight());
  EXPECT_TRUE(r.consistently_oriented());
  EXPECT_NEAR(signed_volume(s.mesh), -volume, 1e-2 * volume);
  for (const auto& m : s.materials) {
    EXPECT_EQ(m.kd, Rgb{0.5f}) << m.name;
    EXPECT_FALSE(m.is_glossy()) << m.name;
    EXPECT_FALSE(m.two_sided_emission);
  }
}

TEST(BuiltinFurnace, ClosedInwardAllEmitting) {
  Scene s = make_builtin_scene("furnace");
  expect_closed_inward(s, 1.0);
  EXPECT_GE(s.mesh.triangle_count(), 200u);
  EXPECT_LE(s.mesh.triangle_count(), 1000u);
  for (size_t t = 0; t < s.mesh.triangle_count(); ++t) {
    ASSERT_EQ(s.material_of(t).Le, Rgb{1.0f});
    Vec3 inward = Vec3{0.5f, 0.5f, 0.5f} - s.mesh.centroid(t);
    EXPECT_GT(dot(unit_normal(s.mesh, t), inward), 0.0f);
  }
  SceneSummary sum = summarize(s);
  EXPECT_NEAR(sum.emitted_power.r, kPi * 6.0, 1e-4);
  EXPECT_NEAR(sum.area, 6.0, 1e-5);
}

TEST(BuiltinFurnace, LShapeClosedNonConvexNonUniform) {
  Scene s = make_builtin_scene("furnace_lshape");
  expect_closed_inward(s, 3.0);  // three unit cubes
  Bounds b = bounds_of(s.mesh);
  EXPECT_NEAR(b.extent().x * b.extent().y * b.extent().z, 4.0, 1e-6);  // hull > volume: non-convex
  std::set<float> levels;
  double floor_area = 0, end_area = 0;
  for (size_t t = 0; t < s.mesh.triangle_count(); ++t) {
    const Material& m = s.material_of(t);
    levels.insert(m.Le.r);
    if (m.Le.r == 1.0f) floor_area += s.mesh.area(t);
    if (m.Le.r == 2.0f) end_area += s.mesh.area(t);
  }
  EXPECT_EQ(levels, (std::set<float>{0.0f, 1.0f, 2.0f}));
  EXPECT_NEAR(floor_area, 3.0, 1e-5);
  EXPECT_NEAR(end_area, 1.0, 1e-5);
  EXPECT_NEAR(summarize(s).emitted_power.r, kPi * (3.0 * 1.0 + 1.0 * 2.0), 1e-4);
  // The camera is inside the L (cell x in [0,1], z in [1,2]).
  EXPECT_GT(s.camera.eye.z, 1.0f);
  EXPECT_LT(s.camera.eye.x, 1.0f);
}

TEST(BuiltinFurnace, SphereClosedInwardWithEmittingCap) {
  Scene s = make_builtin_scene("furnace_sphere");
  // An inscribed icosphere of 1280 faces has slightly less than 4/3 pi volume.
  expect_closed_inward(s, 4.0 / 3.0 * std::numbers::pi);
  EXPECT_EQ(s.mesh.triangle_count(), 1280u);
  double cap = 0, total = 0;
  for (size_t t = 0; t < s.mesh.triangle_count(); ++t) {
    Vec3 c = s.mesh.centroid(t);
    EXPECT_GT(dot(unit_normal(s.mesh, t), -c), 0.0f);
    total += s.mesh.area(t);
    if (s.material_of(t).is_emissive()) {
      cap += s.mesh.area(t);
      EXPECT_GT(c.y, 0.45f);
    }
  }
  // A spherical cap above y = 0.5 covers (1 - 0.5) / 2 = 25% of the sphere.
  EXPECT_NEAR(cap / total, 0.25, 0.03);
}

}  // namespace
}  // namespace metrolux
