// Shading normals of the World (world/world.h shading_normal): the mesh's own where it has
// them, smooth ones split at creases where it has none, so a sphere without normals shades
// smoothly while a box keeps flat faces; and a loaded mesh with normals on some parts only
// (McGuire's sphere box: spheres with vn) keeps them.
#include "metrolux/world/world.h"

#include "support/test_paths.h"

#include "metrolux/scene/load.h"
#include "metrolux/scene/shape_builder.h"

#include <gtest/gtest.h>

#include <cmath>

namespace metrolux {
namespace {

Scene one_material_scene(TriangleMesh mesh) {
  Scene s;
  s.name = "test";
  s.materials = {Material{.name = "white", .kd = Rgb{0.5f}, .Le = Rgb{1.0f}}};
  mesh.material_ids.assign(mesh.triangle_count(), 0);
  s.mesh = std::move(mesh);
  return s;
}

// Largest angle (degrees) between the shading normal at the corners of every patch and dir(p).
template <class Dir>
double worst_angle(const World& w, Dir dir) {
  double worst = 0;
  for (size_t p = 0; p < w.patch_count(); ++p)
    for (auto [b1, b2] : {std::pair{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}, {1 / 3.0f, 1 / 3.0f}}) {
      const Vec3 n = w.shading_normal(p, b1, b2);
      EXPECT_NEAR(length(n), 1.0f, 1e-4f);
      const Vec3 d = dir(w.patch(p).point(b1, b2), p);
      worst = std::max(worst, std::acos(std::clamp(double(dot(n, d)), -1.0, 1.0)) * 180 / M_PI);
    }
  return worst;
}

TEST(ShadingNormals, SphereWithoutNormalsIsSmooth) {
  shapes::MeshBuilder b(false);
  b.icosphere({0, 0, 0}, 1.0f, 2, false, [](Vec3) { return 0u; });
  TriangleMesh mesh = b.take();
  mesh.normals.clear();
  const World w(one_material_scene(std::move(mesh)));
  // Radial direction at the point: the flat facets are off it by up to ~10 degrees at level 2;
  // the smooth normals only by the interpolation error (worst inside a facet, not at corners).
  const double facet = worst_angle(w, [&](Vec3, size_t p) { return w.patch(p).normal; });
  const double radial = worst_angle(w, [](Vec3 x, size_t) { return normalize(x); });
  std::printf("icosphere: shading normal vs geometric up to %.2f deg, vs radial up to %.2f deg\n", facet, radial);
  EXPECT_GT(facet, 5.0) << "shading normals must not be the flat facet normals";
  EXPECT_LT(radial, 3.0);
}

TEST(ShadingNormals, BoxWithoutNormalsStaysFlat) {
  shapes::MeshBuilder b(false);
  b.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0, {0, 0, 1});
  b.quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, 0, {1, 0, 0});
  b.quad({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, 0, {0, 1, 0});
  const World w(one_material_scene(b.take()));
  EXPECT_LT(worst_angle(w, [&](Vec3, size_t p) { return w.patch(p).normal; }), 1e-3)
      << "90-degree creases must split the smooth normals";
}

// A part with (deliberately tilted) normals appended to one without: the first keeps its own,
// the second gets smooth ones (its flat face's normal).
TEST(ShadingNormals, AppendKeepsGivenNormalsAndFillsTheRest) {
  TriangleMesh with, without;
  const Vec3 tilted = normalize(Vec3{0.3f, 0.0f, 1.0f});
  with.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  with.normals = {tilted, tilted, tilted};
  with.triangles = {{0, 1, 2}};
  with.material_ids = {0};
  without.positions = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  without.triangles = {{0, 1, 2}};
  without.material_ids = {0};
  TriangleMesh mesh;
  mesh.append(with, 0);
  mesh.append(without, 0);
  ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
  const World w(one_material_scene(std::move(mesh)));
  EXPECT_GT(dot(w.shading_normal(0, 0.2f, 0.2f), tilted), 0.9999f);
  EXPECT_GT(dot(w.shading_normal(1, 0.2f, 0.2f), Vec3{0, 0, 1}), 0.9999f);
}

TEST(ShadingNormals, PartialNormalsAreKeptAndCompleted) {
  const Scene s = load_scene(test::scene_path("cornell_box_mcguire/CornellBox-Sphere.obj"));
  ASSERT_TRUE(s.mesh.has_normals());
  const World w(s);
  size_t sphere_patches = 0;
  double sphere_facet = 0;
  for (size_t p = 0; p < w.patch_count(); ++p) {
    const bool sphere = w.material(p).name.find("Sphere") != std::string::npos;
    if (!sphere) continue;
    ++sphere_patches;
    sphere_facet = std::max(sphere_facet, double(1 - dot(w.shading_normal(p, 0, 0), w.patch(p).normal)));
  }
  EXPECT_GT(sphere_patches, 1000u);
  EXPECT_GT(sphere_facet, 1e-3) << "the spheres' vn must be used";
  // Walls: flat (their normals are the faces' or unknown and smoothed within the crease angle).
  for (size_t p = 0; p < w.patch_count(); ++p)
    if (w.material(p).name.find("Wall") != std::string::npos || w.material(p).name == "floor") {
      EXPECT_GT(dot(w.shading_normal(p, 0.3f, 0.3f), w.patch(p).normal), 0.999f) << w.material(p).name;
    }
}

}  // namespace
}  // namespace metrolux
