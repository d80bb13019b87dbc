// Metrolux JSON scene format: transforms, material overrides, quad emitters, camera and render
// settings (expected values computed by hand from the JSON written here).
#include "metrolux/scene/load.h"
#include "metrolux/util/error.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

using test::TempDir;

// Unit square in z = 0 with material "white" (kd 0.5) from an MTL.
void write_square(const TempDir& d) {
  d.write("sq.mtl", "newmtl white\nKd 0.5 0.5 0.5\nKs 0 0 0\n");
  d.write("sq.obj", "mtllib sq.mtl\nusemtl white\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
}

TEST(JsonScene, TransformOverrideEmitterCameraRender) {
  TempDir d;
  write_square(d);
  std::string path = d.write("scene.json", R"({
    "meshes": [
      {"file": "sq.obj", "transform": {"translate": [10, 0, 0], "scale": 2}},
      {"file": "sq.obj", "transform": {"rotate_deg": [0, 1, 0, 90]}, "material": {"kd": [0.1, 0.2, 0.3]}}
    ],
    "materials": {"white": {"ks": 0.25, "exponent": 50}},
    "emitters": [{"type": "quad", "corner": [0, 5, 0], "edge1": [0, 0, 1], "edge2": [1, 0, 0],
                  "radiance": [4, 5, 6]}],
    "camera": {"eye": [0, 1, 10], "target": [0, 1, 0], "fov": 30, "width": 320, "height": 240},
    "render": {"method": "metropolis", "rays": 123456, "spp": 4, "seed": 7, "patches": 5000, "time_seconds": 2.5}
  })");
  Scene s = load_scene(path);
  ASSERT_EQ(s.mesh.triangle_count(), 6u);

  // Mesh 0: scaled by 2 then moved by +10 in x -> x in [10, 12], y in [0, 2].
  Bounds b0;
  for (size_t t = 0; t < 2; ++t)
    for (int c = 0; c < 3; ++c) b0.extend(s.mesh.vertex(t, c));
  EXPECT_FLOAT_EQ(b0.lo.x, 10);
  EXPECT_FLOAT_EQ(b0.hi.x, 12);
  EXPECT_FLOAT_EQ(b0.hi.y, 2);
  // Mesh 1: rotated +90 degrees about y: (1,0,0) -> (0,0,-1).
  Bounds b1;
  for (size_t t = 2; t < 4; ++t)
    for (int c = 0; c < 3; ++c) b1.extend(s.mesh.vertex(t, c));
  EXPECT_NEAR(b1.lo.z, -1, 1e-6);
  EXPECT_NEAR(b1.hi.x, 0, 1e-6);
  EXPECT_NEAR(b1.lo.x, 0, 1e-6);

  // Named override (ks, exponent) on both; mesh override (kd) only on mesh 1.
  const Material& m0 = s.material_of(0);
  const Material& m1 = s.material_of(2);
  EXPECT_FLOAT_EQ(m0.kd.r, 0.5f);
  EXPECT_FLOAT_EQ(m0.ks.g, 0.25f);
  EXPECT_FLOAT_EQ(m0.exponent, 50);
  EXPECT_FLOAT_EQ(m1.kd.g, 0.2f);
  EXPECT_FLOAT_EQ(m1.ks.b, 0.25f);

  // Quad emitter: two triangles, area 1, front along edge1 x edge2 = z x x = +y.
  SceneSummary sum = summarize(s);
  EXPECT_EQ(sum.emissive_triangles, 2u);
  for (size_t t = 4; t < 6; ++t) {
    const Material& e = s.material_of(t);
    EXPECT_FLOAT_EQ(e.Le.b, 6);
    EXPECT_FALSE(e.two_sided_emission);
    Vec3 n = normalize(s.mesh.cross_normal(t));
    EXPECT_NEAR(n.y, 1, 1e-6);
    EXPECT_NEAR(s.mesh.area(t), 0.5, 1e-6);
  }
  EXPECT_NEAR(sum.emitted_power.g, kPi * 1.0 * 5, 1e-4);

  ASSERT_TRUE(s.has_camera);
  EXPECT_FLOAT_EQ(s.camera.eye.z, 10);
  EXPECT_FLOAT_EQ(s.camera.target.y, 1);
  EXPECT_FLOAT_EQ(s.camera.fov_y_deg, 30);
  EXPECT_EQ(s.camera.width, 320);
  EXPECT_EQ(s.camera.height, 240);

  // The render block is kept as written; cli/settings.h checks and applies it (tests/cli).
  EXPECT_EQ(s.settings.file, path);
  EXPECT_EQ(s.settings.values["method"], "metropolis");
  EXPECT_EQ(s.settings.values["rays"], 123456);
  EXPECT_EQ(s.settings.values["spp"], 4);
  EXPECT_EQ(s.settings.values["seed"], 7);
  EXPECT_EQ(s.settings.values["patches"], 5000);
  EXPECT_DOUBLE_EQ(s.settings.values["time_seconds"].get<double>(), 2.5);
}

TEST(JsonScene, MatrixTransformAndTwoSidedEmitter) {
  TempDir d;
  write_square(d);
  // Row-major matrix: mirror x (negative determinant) and move +3 in y.
  std::string path = d.write("m.json", R"({
    "meshes": [{"file": "sq.obj", "transform": {"matrix": [-1,0,0,0, 0,1,0,3, 0,0,1,0, 0,0,0,1]}}],
    "emitters": [{"corner": [0,0,1], "edge1": [1,0,0], "edge2": [0,1,0], "radiance": 2, "two_sided": true}]
  })");
  Scene s = load_scene(path);
  ASSERT_EQ(s.mesh.triangle_count(), 4u);
  Bounds b = bounds_of(s.mesh);
  EXPECT_FLOAT_EQ(b.lo.x, -1);
  EXPECT_FLOAT_EQ(b.hi.y, 4);
  // The square's winding normal was +z; the mirror keeps it +z (corners swapped).
  EXPECT_GT(s.mesh.cross_normal(0).z, 0);
  EXPECT_TRUE(s.material_of(2).two_sided_emission);
  EXPECT_FALSE(s.has_camera);
  EXPECT_TRUE(s.settings.values.empty());
}

TEST(JsonScene, MeshPathsAreRelativeToTheJsonFile) {
  TempDir d;
  write_square(d);
  // Loading through a path with a directory component other than the working directory.
  Scene s = load_scene(d.write("rel.json", R"({"meshes": [{"file": "./sq.obj"}]})"));
  EXPECT_EQ(s.mesh.triangle_count(), 2u);
}

TEST(JsonScene, MatrixCombinedWithTranslateIsAnError) {
  TempDir d;
  write_square(d);
  std::string path = d.write("x.json", R"({"meshes": [{"file": "sq.obj",
      "transform": {"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "translate": [1,2,3]}}]})");
  EXPECT_THROW(load_scene(path), Error);
}

}  // namespace
}  // namespace metrolux
