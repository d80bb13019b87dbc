// Every scene file in data/scenes loads with the triangle count, bounds, materials and
// emitters that data/scenes/README.md lists for it (expected numbers are copied from the
// README table, which was produced by independent tools, not from this loader).
#include "metrolux/material/conductors.h"
#include "metrolux/material/microfacet.h"
#include "metrolux/scene/gltf_loader.h"
#include "metrolux/scene/json_scene.h"
#include "metrolux/scene/load.h"
#include "metrolux/scene/tungsten_scene.h"
#include "metrolux/util/log.h"
#include "metrolux/util/error.h"
#include "support/test_paths.h"

#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <string>

#include <cmath>
#include <map>

namespace metrolux {
namespace {

// A readable, stable CTest name for a file case: its base name, non-alphanumerics as '_'.
template <typename Case>
std::string file_case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string name = info.param.file;
  name = name.substr(name.find_last_of('/') + 1);
  name = name.substr(0, name.find_last_of('.'));
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
}

using test::scene_path;

// Bounds match within 1e-3 of the box diagonal per coordinate.
void expect_bounds(const Scene& s, Vec3 lo, Vec3 hi) {
  Bounds b = bounds_of(s.mesh);
  float tol = 1e-3f * length(hi - lo);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(b.lo[a], lo[a], tol) << s.name << " axis " << a;
    EXPECT_NEAR(b.hi[a], hi[a], tol) << s.name << " axis " << a;
  }
}

const Material* find_material(const Scene& s, const std::string& name) {
  for (const auto& m : s.materials)
    if (m.name == name) return &m;
  return nullptr;
}

void expect_rgb(Rgb got, Rgb want, float tol = 1e-5f) {
  EXPECT_NEAR(got.r, want.r, tol);
  EXPECT_NEAR(got.g, want.g, tol);
  EXPECT_NEAR(got.b, want.b, tol);
}

// Unit normal (winding) of every emissive triangle.
std::vector<Vec3> emitter_normals(const Scene& s) {
  std::vector<Vec3> out;
  for (size_t t = 0; t < s.mesh.triangle_count(); ++t)
    if (s.material_of(t).is_emissive()) out.push_back(normalize(s.mesh.cross_normal(t)));
  return out;
}

// ---- OBJ: tinyobjloader Cornell box (Ka-as-emission convention) -------------------------------

class TinyObjBox : public ::testing::TestWithParam<const char*> {};

TEST_P(TinyObjBox, CountsBoundsAndKaEmitter) {
  Scene s = load_scene(scene_path(std::string("cornell_box_tinyobjloader/") + GetParam()));
  EXPECT_EQ(s.mesh.triangle_count(), 36u);
  expect_bounds(s, {0, 0, 0}, {556, 548.8f, 559.2f});
  const Material* light = find_material(s, "light");
  ASSERT_NE(light, nullptr);
  expect_rgb(light->Le, Rgb(20.0f));
  const Material* red = find_material(s, "red");
  ASSERT_NE(red, nullptr);
  expect_rgb(red->kd, {1, 0, 0});
  EXPECT_FALSE(red->is_emissive());
  SceneSummary sum = summarize(s);
  EXPECT_EQ(sum.emissive_triangles, 2u);
  // The light quad hangs under the ceiling and must emit downwards (its winding normal).
  for (Vec3 n : emitter_normals(s)) EXPECT_LT(n.y, -0.99f);
}

INSTANTIATE_TEST_SUITE_P(Files, TinyObjBox, ::testing::Values("cornell_box.obj", "cornell_box_multimaterial.obj"));

TEST(ObjLoader, MultimaterialObjectGetsBothMaterials) {
  Scene a = load_scene(scene_path("cornell_box_tinyobjloader/cornell_box.obj"));
  Scene b = load_scene(scene_path("cornell_box_tinyobjloader/cornell_box_multimaterial.obj"));
  auto histogram = [](const Scene& s) {
    std::map<std::string, int> h;
    for (size_t t = 0; t < s.mesh.triangle_count(); ++t) ++h[s.material_of(t).name];
    return h;
  };
  // The second usemtl inside one object changes some faces' material, so the per-material
  // triangle histograms differ while the total stays 36.
  EXPECT_NE(histogram(a), histogram(b));
}

// ---- OBJ: McGuire Cornell boxes (CRLF, negative indices) --------------------------------------

struct McGuireCase {
  const char* file;
  size_t triangles;
  Vec3 lo, hi;
  Rgb light_Le;  // zero: no emitter
};

class McGuire : public ::testing::TestWithParam<McGuireCase> {};

TEST_P(McGuire, CountsBoundsAndEmitter) {
  const McGuireCase& c = GetParam();
  Scene s = load_scene(scene_path(std::string("cornell_box_mcguire/") + c.file));
  EXPECT_EQ(s.mesh.triangle_count(), c.triangles);
  expect_bounds(s, c.lo, c.hi);
  SceneSummary sum = summarize(s);
  if (is_black(c.light_Le)) {
    EXPECT_EQ(sum.emissive_triangles, 0u);
  } else {
    const Material* light = find_material(s, "light");
    ASSERT_NE(light, nullptr);
    expect_rgb(light->Le, c.light_Le);
    EXPECT_EQ(sum.emissive_triangles, 2u);
    for (Vec3 n : emitter_normals(s)) EXPECT_LT(n.y, -0.99f) << "light must face down";
  }
  for (const auto& m : s.materials) {
    for (int ch = 0; ch < 3; ++ch) EXPECT_LE(m.kd[ch] + m.ks[ch], 1.0f + 1e-6f) << m.name;
  }
}

const Vec3 kBoxLo{-1.02f, 0, -1.04f};
INSTANTIATE_TEST_SUITE_P(
    Files, McGuire,
    ::testing::Values(
        McGuireCase{"CornellBox-Original.obj", 36, kBoxLo, {1.00f, 1.99f, 0.99f}, {17, 12, 4}},
        McGuireCase{"CornellBox-Mirror.obj", 36, kBoxLo, {1.00f, 1.99f, 0.99f}, {17, 12, 4}},
        McGuireCase{"CornellBox-Empty-RG.obj", 12, kBoxLo, {1.00f, 1.99f, 0.99f}, {17, 12, 4}},
        McGuireCase{"CornellBox-Empty-CO.obj", 12, kBoxLo, {1.00f, 1.99f, 0.99f}, {10, 10, 10}},
        McGuireCase{"CornellBox-Empty-White.obj", 12, kBoxLo, {1.00f, 1.99f, 0.99f}, {10, 10, 10}},
        // Empty-Squashed: the README box [.., 1.0041 ..] covers its 2,574 `v` lines, most of them
        // unused (the water's); the 12 faces span the squashed box, as in the Sphere row.
        McGuireCase{"CornellBox-Empty-Squashed.obj", 12, kBoxLo, {1.0f, 1.59f, 0.99f}, {10, 10, 10}},
        McGuireCase{"CornellBox-Sphere.obj", 2188, kBoxLo, {1.0f, 1.59f, 0.99f}, {10, 10, 10}},
        McGuireCase{"CornellBox-Glossy.obj", 1112, {-1.02f, -0.0001f, -1.04f}, {1.0f, 1.59f, 0.99f}, {10, 10, 10}},
        McGuireCase{"CornellBox-Water.obj", 7088, kBoxLo, {1.0041f, 1.59f, 0.99f}, {10, 10, 10}},
        McGuireCase{"water.obj", 4900, {-1.0f, 0, -1.02f}, {1.0041f, 0.2524f, 0.989f}, {0, 0, 0}}),
    file_case_name<McGuireCase>);

TEST(ObjLoader, McGuireMaterialMapping) {
  Scene s = load_scene(scene_path("cornell_box_mcguire/CornellBox-Original.obj"));
  const Material* left = find_material(s, "leftWall");
  ASSERT_NE(left, nullptr);
  expect_rgb(left->kd, {0.63f, 0.065f, 0.05f});
  expect_rgb(left->ks, Rgb(0.0f));
  EXPECT_FLOAT_EQ(left->exponent, 10.0f);
  Scene g = load_scene(scene_path("cornell_box_mcguire/CornellBox-Glossy.obj"));
  const Material* floor = find_material(g, "floor");
  ASSERT_NE(floor, nullptr);
  EXPECT_NEAR(floor->ks.b, 0.3f, 1e-6f);  // kd.b + ks.b = 0.98 <= 1: unchanged
  EXPECT_FLOAT_EQ(floor->exponent, 80.0f);
  // kd 0.725 + ks 0.3 > 1 in red: scaled down to sum 1 keeping the ratio.
  EXPECT_NEAR(floor->kd.r + floor->ks.r, 1.0f, 1e-5f);
  EXPECT_NEAR(floor->kd.r / floor->ks.r, 0.725f / 0.3f, 1e-4f);
}

TEST(ObjLoader, RefractiveIllumBecomesGlass) {
  Scene s = load_scene(scene_path("cornell_box_mcguire/CornellBox-Sphere.obj"));
  const Material* sphere = find_material(s, "rightSphere");  // illum 7, Tf 0.1, Ni 2.5
  ASSERT_NE(sphere, nullptr);
  EXPECT_EQ(sphere->bsdf.type, BsdfType::dielectric);
  EXPECT_FLOAT_EQ(sphere->bsdf.ior, 2.5f);
  EXPECT_LT(sphere->bsdf.alpha, kMinMicrofacetAlpha);  // smooth
  expect_rgb(sphere->bsdf.transmittance, Rgb(0.9f));   // 1 - Tf, as G3D reads McGuire's files
  // The solver's fit: no diffuse part, a narrow lobe of the Fresnel reflection.
  EXPECT_LT(max_component(sphere->kd), 1e-3f);
  EXPECT_GT(sphere->ks.g, 0.1f);
  EXPECT_FALSE(sphere->is_emissive());
  const Material* mirror = find_material(s, "leftSphere");  // illum 5: stays the modified Phong
  ASSERT_NE(mirror, nullptr);
  EXPECT_EQ(mirror->bsdf.type, BsdfType::phong);
  expect_rgb(mirror->ks, Rgb(0.95f));
}

// ---- PLY --------------------------------------------------------------------------------------

struct PlyCase {
  const char* file;
  size_t triangles;
};
class Ply : public ::testing::TestWithParam<PlyCase> {};

TEST_P(Ply, TriangleCountAndDefaultMaterial) {
  Scene s = load_scene(scene_path(GetParam().file));
  EXPECT_EQ(s.mesh.triangle_count(), GetParam().triangles);
  ASSERT_EQ(s.materials.size(), 1u);
  expect_rgb(s.materials[0].kd, Rgb(0.75f));
  EXPECT_EQ(summarize(s).emissive_triangles, 0u);
  EXPECT_FALSE(s.has_camera);
}

INSTANTIATE_TEST_SUITE_P(Files, Ply,
                         ::testing::Values(PlyCase{"beethoven/beethoven.ply", 5030},
                                           PlyCase{"stanford_bunny/bun_zipper.ply", 69451},
                                           PlyCase{"stanford_bunny/bun_zipper_res2.ply", 16301},
                                           PlyCase{"stanford_bunny/bun_zipper_res3.ply", 3851},
                                           PlyCase{"stanford_bunny/bun_zipper_res4.ply", 948}),
                         file_case_name<PlyCase>);

TEST(PlyLoader, Bounds) {
  expect_bounds(load_scene(scene_path("beethoven/beethoven.ply")), {-4.64855f, -6.03088f, -3.31909f},
                {4.64855f, 5.54417f, 3.34742f});
  expect_bounds(load_scene(scene_path("stanford_bunny/bun_zipper.ply")), {-0.09469f, 0.032987f, -0.061874f},
                {0.061009f, 0.187321f, 0.0588f});
}

// ---- glTF -------------------------------------------------------------------------------------

struct GltfCase {
  const char* file;
  size_t triangles;
  Vec3 lo, hi;
};
class Gltf : public ::testing::TestWithParam<GltfCase> {};

TEST_P(Gltf, CountsBoundsNoEmitter) {
  const GltfCase& c = GetParam();
  Scene s = load_scene(scene_path(c.file));
  EXPECT_EQ(s.mesh.triangle_count(), c.triangles);
  expect_bounds(s, c.lo, c.hi);
  EXPECT_EQ(summarize(s).emissive_triangles, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Files, Gltf,
    ::testing::Values(GltfCase{"gltf/Box/Box.gltf", 12, {-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}},
                      GltfCase{"gltf/BoxTextured/BoxTextured.gltf", 12, {-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}},
                      GltfCase{"gltf/Cameras/Cameras.gltf", 2, {0, 0, -0.7076f}, {1, 0.7066f, 0}},
                      GltfCase{"gltf/Cube/Cube.gltf", 12, {-1, -1, -1}, {1, 1, 1}},
                      GltfCase{"gltf/SimpleMeshes/SimpleMeshes.gltf", 2, {0, 0, 0}, {2, 1, 0}},
                      GltfCase{"gltf/Triangle/Triangle.gltf", 1, {0, 0, 0}, {1, 1, 0}}),
    file_case_name<GltfCase>);

TEST(GltfLoader, BoxMaterialFollowsMetallicDefault) {
  // Box: baseColorFactor (0.8, 0, 0), metallic and roughness unset (spec default 1): a pure
  // metal of GGX alpha 1; the solver's fit has kd = 0, a red lobe (Schlick of f0 = base: the
  // green and blue channels only reflect at grazing) and exponent 2/1 - 2 clamped to 1.
  Scene s = load_scene(scene_path("gltf/Box/Box.gltf"));
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_EQ(m.bsdf.type, BsdfType::gltf_pbr);
  EXPECT_FLOAT_EQ(m.bsdf.metallic, 1.0f);
  EXPECT_FLOAT_EQ(m.bsdf.alpha, 1.0f);
  expect_rgb(m.bsdf.albedo, {0.8f, 0, 0});
  expect_rgb(m.kd, Rgb(0.0f));
  EXPECT_GT(m.ks.r, 0.3f);  // 0.44: a GGX lobe of alpha 1 loses much of its energy to masking
  EXPECT_LT(m.ks.g, 0.15f);
  EXPECT_GT(m.ks.r, 3 * m.ks.g);
  EXPECT_FLOAT_EQ(m.exponent, 1.0f);
}

TEST(GltfLoader, TexturedBaseColorUsesMeanTexel) {
  // BoxTextured: metallic 0, baseColor from the texture only -> kd is the mean texel, strictly
  // between black and white and grey-ish (Cesium logo on white-ish background).
  Scene s = load_scene(scene_path("gltf/BoxTextured/BoxTextured.gltf"));
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  for (int c = 0; c < 3; ++c) {
    EXPECT_GT(m.kd[c], 0.05f);
    EXPECT_LT(m.kd[c] + m.ks[c], 1.0f + 1e-6f);
  }
  // The dielectric specular lobe of f0 = 0.04 (its fit, averaged over incidence: grazing adds).
  EXPECT_GT(m.ks.r, 0.02f);
  EXPECT_LT(m.ks.r, 0.15f);
}

TEST(GltfLoader, PbrMapping) {
  Material dielectric = gltf_pbr_to_phong("d", {0.5f, 0.25f, 1.0f}, 0.0f, 0.5f, Rgb(0.0f));
  // ks = 0.04 except where kd = base already reaches 1 (blue): there ks is cut to 1 - kd = 0.
  expect_rgb(dielectric.kd, {0.5f, 0.25f, 1.0f});
  expect_rgb(dielectric.ks, {0.04f, 0.04f, 0.0f});
  // roughness 0.5 -> alpha 0.25 -> n = 2/0.0625 - 2 = 30
  EXPECT_NEAR(dielectric.exponent, 30.0f, 1e-3f);
  Material metal = gltf_pbr_to_phong("m", {0.9f, 0.6f, 0.3f}, 1.0f, 0.0f, {1, 2, 3});
  expect_rgb(metal.kd, Rgb(0.0f));
  expect_rgb(metal.ks, {0.9f, 0.6f, 0.3f});
  EXPECT_FLOAT_EQ(metal.exponent, 10000.0f);
  expect_rgb(metal.Le, {1, 2, 3});
}

TEST(GltfLoader, SimpleMeshesInstancesBothNodes) {
  Scene s = load_scene(scene_path("gltf/SimpleMeshes/SimpleMeshes.gltf"));
  ASSERT_EQ(s.mesh.triangle_count(), 2u);
  // The second instance is the first shifted by +1 in x.
  Vec3 c0 = s.mesh.centroid(0), c1 = s.mesh.centroid(1);
  EXPECT_NEAR(std::abs(c1.x - c0.x), 1.0f, 1e-6f);
  EXPECT_NEAR(c1.y, c0.y, 1e-6f);
}

TEST(GltfLoader, CamerasSceneHasPerspectiveCamera) {
  Scene s = load_scene(scene_path("gltf/Cameras/Cameras.gltf"));
  ASSERT_TRUE(s.has_camera);
  EXPECT_NEAR(s.camera.fov_y_deg, 0.7f * 180.0f / kPi, 1e-4f);
  expect_rgb({s.camera.eye.x, s.camera.eye.y, s.camera.eye.z}, {0.5f, 0.5f, 3.0f});
  Vec3 dir = normalize(s.camera.target - s.camera.eye);
  EXPECT_NEAR(dir.z, -1.0f, 1e-6f);  // node has no rotation: looks along -z
  EXPECT_EQ(s.camera.height, 512);
  EXPECT_EQ(s.camera.width, 512);  // aspectRatio 1
  Scene box = load_scene(scene_path("gltf/Box/Box.gltf"));
  EXPECT_FALSE(box.has_camera);
}

// ---- Tungsten staircase ------------------------------------------------------------------------

// Triangles of `mesh` that are degenerate by an independent double-precision test: a repeated
// index, or twice the area at most `rel` times the squared longest edge.
size_t count_degenerate(const TriangleMesh& mesh, double rel) {
  size_t n = 0;
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++n;
      continue;
    }
    double p[3][3];
    for (int c = 0; c < 3; ++c)
      for (int a = 0; a < 3; ++a) p[c][a] = mesh.positions[t[c]][a];
    double e0[3], e1[3], e2[3];
    for (int a = 0; a < 3; ++a) {
      e0[a] = p[1][a] - p[0][a];
      e1[a] = p[2][a] - p[0][a];
      e2[a] = p[2][a] - p[1][a];
    }
    double cx = e0[1] * e1[2] - e0[2] * e1[1], cy = e0[2] * e1[0] - e0[0] * e1[2], cz = e0[0] * e1[1] - e0[1] * e1[0];
    double area2 = std::sqrt(cx * cx + cy * cy + cz * cz);
    auto l2 = [](const double* e) { return e[0] * e[0] + e[1] * e[1] + e[2] * e[2]; };
    double longest2 = std::max({l2(e0), l2(e1), l2(e2)});
    if (area2 <= rel * longest2) ++n;
  }
  return n;
}

TEST(TungstenScene, StaircaseLoads) {
  METROLUX_REQUIRE_LARGE_SCENE("staircase_bitterli/scene.json");
  const std::string path = test::large_scene_path("staircase_bitterli/scene.json");
  // Before clean-up: exactly the README's count (meshes + 2 for the quad light), the triangles
  // of the meshes whose bsdf is the dielectric "Glass" included (counted here from the OBJ
  // files themselves).
  size_t glass_triangles = 0;
  {
    const nlohmann::json root = nlohmann::json::parse(std::ifstream(path));
    for (const auto& p : root["primitives"]) {
      if (!p.contains("bsdf") || !p["bsdf"].is_string() || p["bsdf"].get<std::string>() != "Glass") continue;
      std::string file = p["file"].get<std::string>();
      file = test::large_scene_path("staircase_bitterli/" + file.substr(0, file.size() - 4) + ".obj");
      std::ifstream obj(file);
      for (std::string line; std::getline(obj, line);) glass_triangles += line.rfind("f ", 0) == 0;
    }
  }
  EXPECT_GT(glass_triangles, 1000u);
  Scene raw = load_json_scene(path);
  EXPECT_EQ(raw.mesh.triangle_count(), 262661u + 2u);
  // clean_mesh then drops the zero-area triangles the meshes contain; bracket the count by an
  // independent double-precision degeneracy test with thresholds around clean_mesh's 1e-12.
  size_t degenerate_strict = count_degenerate(raw.mesh, 0.0), degenerate_loose = count_degenerate(raw.mesh, 1e-9);
  Scene s = load_scene(path);
  EXPECT_LE(s.mesh.triangle_count(), raw.mesh.triangle_count() - degenerate_strict);
  EXPECT_GE(s.mesh.triangle_count(), raw.mesh.triangle_count() - degenerate_loose);
  expect_bounds(s, {-4.10702f, -0.16345f, -5.20437f}, {2.502924f, 7.158412f, 5.134012f});
  SceneSummary sum = summarize(s);
  EXPECT_EQ(sum.emissive_triangles, 2u);
  // Quad light: emission 30, area 2.064 x 2.161, centred at (-0.481, 7.141, -1.653), facing down
  // (rotated 180 degrees about z from Tungsten's +y).
  double area = 0;
  for (size_t t = 0; t < s.mesh.triangle_count(); ++t) {
    if (!s.material_of(t).is_emissive()) continue;
    expect_rgb(s.material_of(t).Le, Rgb(30.0f));
    area += s.mesh.area(t);
    Vec3 c = s.mesh.centroid(t);
    EXPECT_NEAR(c.y, 7.1406f, 1e-3f);
    EXPECT_LT(normalize(s.mesh.cross_normal(t)).y, -0.99f);
  }
  EXPECT_NEAR(area, 2.064492702 * 2.160748243, 1e-3);
  ASSERT_TRUE(s.has_camera);
  EXPECT_EQ(s.camera.width, 720);
  EXPECT_EQ(s.camera.height, 1280);
  EXPECT_NEAR(s.camera.eye.x, 0.0324f, 1e-3f);
  EXPECT_NEAR(s.camera.eye.z, 4.882f, 1e-3f);
  // Horizontal 35 degrees at 720x1280 -> vertical 2 atan(tan(17.5 deg) * 1280/720).
  double fov_y = 2 * std::atan(std::tan(17.5 * kPi / 180) * 1280.0 / 720.0) * 180 / kPi;
  EXPECT_NEAR(s.camera.fov_y_deg, fov_y, 1e-3);
  // Material mapping: 24 named bsdfs resolved.
  const Material* chair = find_material(s, "ChairSeat");
  ASSERT_NE(chair, nullptr);
  expect_rgb(chair->kd, {0.117647f, 0.054902f, 0.0666667f});
  const Material* paint = find_material(s, "WhitePaint");  // rough_plastic, albedo 0.578596, ior 1.5
  ASSERT_NE(paint, nullptr);
  EXPECT_EQ(paint->bsdf.type, BsdfType::coated_diffuse);
  EXPECT_FLOAT_EQ(paint->bsdf.alpha, 0.2f);
  EXPECT_FLOAT_EQ(paint->bsdf.ior, 1.5f);
  // The solver's fit of it: the diffuse part within 0.01 of Tungsten's substrate albedo (an
  // independent formula), the coat's lobe width 2/alpha^2 - 2.
  EXPECT_NEAR(paint->kd.g, tungsten::plastic_diffuse_albedo(Rgb(0.578596f), 1.5, Rgb(0.0f)).g, 0.01f);
  EXPECT_NEAR(paint->exponent, 2 / (0.2 * 0.2) - 2, 1e-3);
  const Material* white = find_material(s, "White");  // lambert: the albedo as it is
  ASSERT_NE(white, nullptr);
  expect_rgb(white->kd, Rgb(0.691535f));
  size_t glass = 0;  // the chandelier's glass is rendered: a smooth dielectric
  for (size_t t = 0; t < s.mesh.triangle_count(); ++t)
    glass += s.material_of(t).name == "Glass" && s.material_of(t).bsdf.type == BsdfType::dielectric;
  EXPECT_GT(glass, 1000u);
  const Material* floor = find_material(s, "WoodFloor");  // textured: mean texel, not grey 0.5
  ASSERT_NE(floor, nullptr);
  EXPECT_GT(floor->kd.r, floor->kd.b);  // wood is reddish-brown
  const Material* gold = find_material(s, "Gold");
  ASSERT_NE(gold, nullptr);
  EXPECT_EQ(gold->bsdf.type, BsdfType::conductor);
  EXPECT_LT(gold->bsdf.alpha, kMinMicrofacetAlpha);
  EXPECT_GT(gold->ks.r, gold->ks.b + 0.2f);  // the fit keeps gold's colour
  expect_rgb(gold->kd, Rgb(0.0f));
  const Material* brass = find_material(s, "Brass");  // rough_conductor VN, roughness 0.1
  ASSERT_NE(brass, nullptr);
  EXPECT_EQ(brass->bsdf.type, BsdfType::conductor);
  EXPECT_FLOAT_EQ(brass->bsdf.alpha, 0.1f);
  EXPECT_NEAR(brass->bsdf.eta.r, named_conductor("VN")->eta.r, 1e-6f);
}

// Tungsten's plastic, by an independent quadrature of the textbook Fresnel equations (Simpson in
// theta, double): the hemispherical Fresnel averages, the substrate albedo of the staircase's
// paint, and energy conservation (a lossless coat on a white substrate reflects everything:
// kd + ks = 1, which holds only if both averages and the 1/ior^2 dilution are right).
double fresnel(double n1, double n2, double cos_i) {
  double sin_t = n1 / n2 * std::sqrt(std::max(0.0, 1 - cos_i * cos_i));
  if (sin_t >= 1) return 1;
  double cos_t = std::sqrt(1 - sin_t * sin_t);
  double rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
  double rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
  return 0.5 * (rs * rs + rp * rp);
}
double hemispherical_fresnel(double n1, double n2) {  // int F 2 cos sin dtheta over [0, pi/2]
  const int n = 20000;
  const double h = 0.5 * kPi / n;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    double t = i * h, f = fresnel(n1, n2, std::cos(t)) * 2 * std::cos(t) * std::sin(t);
    sum += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
  }
  return sum * h / 3;
}

TEST(TungstenScene, PlasticMapping) {
  const double f_out = hemispherical_fresnel(1.0, 1.5), f_in = hemispherical_fresnel(1.5, 1.0);
  EXPECT_NEAR(tungsten::diffuse_fresnel(1 / 1.5), f_out, 2e-4);
  EXPECT_NEAR(tungsten::diffuse_fresnel(1.5), f_in, 2e-3);  // the TIR kink limits the trapezoid rule
  EXPECT_NEAR(f_out, 0.0918, 1e-3);
  EXPECT_NEAR(f_in, 0.596, 2e-3);
  const double a = 0.578596;
  const double expected = (1 - f_out) * (1 - f_out) / 2.25 * a / (1 - a * f_in);
  EXPECT_NEAR(tungsten::plastic_diffuse_albedo(Rgb(float(a)), 1.5, Rgb(0.0f)).g, expected, 2e-3);
  EXPECT_LT(expected, 0.6 * a);  // the coat takes a good part of the substrate's albedo away
  for (double ior : {1.3, 1.5, 2.0})
    EXPECT_NEAR(tungsten::plastic_diffuse_albedo(Rgb(1.0f), ior, Rgb(0.0f)).r + tungsten::diffuse_fresnel(1 / ior), 1.0,
                4e-3)
        << "ior " << ior;
  // Absorption in the coat: exp(-2 thickness sigma_a) on top.
  EXPECT_NEAR(tungsten::plastic_diffuse_albedo(Rgb(0.5f), 1.5, Rgb(0.25f)).b,
              tungsten::plastic_diffuse_albedo(Rgb(0.5f), 1.5, Rgb(0.0f)).b * std::exp(-0.5), 1e-5);
}

}  // namespace
}  // namespace metrolux
