// Textures read by the loaders (texture/texture.h): OBJ vt and map_Kd / map_d (as PNG through
// stb_image and PFM through image/), shared between materials, the constant the texture's mean;
// the staircase with every one of its albedo textures.
#include "temp_dir.h"

#include "metrolux/image/image.h"
#include "metrolux/scene/load.h"
#include "metrolux/util/error.h"
#include "support/test_paths.h"

#include <gtest/gtest.h>

#include <set>

namespace metrolux {
namespace {

const Material* find(const Scene& s, const std::string& name) {
  for (const Material& m : s.materials)
    if (m.name == name) return &m;
  return nullptr;
}

TEST(TextureLoading, ObjMapKdAndMapDWithTextureCoordinates) {
  test::TempDir dir;
  // 2 x 1 textures: colour (0.2, 0.4, 0.6) | (0.6, 0.4, 0.2) linear (PFM); mask 1 | 0 (PNG).
  Image colour(2, 1);
  colour.at(0, 0) = {0.2f, 0.4f, 0.6f};
  colour.at(1, 0) = {0.6f, 0.4f, 0.2f};
  write_image(colour, dir.file("colour.pfm"));
  Image mask(2, 1);
  mask.at(0, 0) = Rgb(1.0f);
  mask.at(1, 0) = Rgb(0.0f);
  write_image(mask, dir.file("mask.png"));
  dir.write("quad.mtl",
            "newmtl painted\nKd 0.9 0.9 0.9\nmap_Kd colour.pfm\n"
            "newmtl painted_too\nKd 0.9 0.9 0.9\nmap_Kd -clamp on colour.pfm\n"
            "newmtl leaf\nKd 0.5 0.5 0.5\nmap_d mask.png\n");
  dir.write("quad.obj",
            "mtllib quad.mtl\n"
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
            "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "usemtl painted\nf 1/1 2/2 3/3\n"
            "usemtl painted_too\nf 1/1 3/3 4/4\n"
            "v 0 0 1\nv 1 0 1\nv 1 1 1\nusemtl leaf\nf 5/1 6/2 7/3\n");
  const Scene s = load_scene(dir.file("quad.obj"));
  ASSERT_TRUE(s.mesh.has_uvs());
  ASSERT_EQ(s.mesh.uvs.size(), s.mesh.positions.size());
  // OBJ's v points up; stored as 1 - v (row 0 at the top).
  for (size_t v = 0; v < s.mesh.positions.size(); ++v) {
    const Vec3 p = s.mesh.positions[v];
    EXPECT_NEAR(s.mesh.uvs[v].x, p.x, 1e-6f);
    EXPECT_NEAR(s.mesh.uvs[v].y, 1 - p.y, 1e-6f);
  }
  const Material* painted = find(s, "painted");
  const Material* too = find(s, "painted_too");
  const Material* leaf = find(s, "leaf");
  ASSERT_TRUE(painted && too && leaf);
  ASSERT_TRUE(painted->kd_map.valid());
  EXPECT_EQ(painted->kd_map.id, too->kd_map.id);  // decoded once, shared
  EXPECT_EQ(s.textures.size(), 2u);
  EXPECT_EQ(painted->kd_map.wrap_u, Wrap::repeat);
  EXPECT_EQ(too->kd_map.wrap_u, Wrap::clamp);
  // The constant is the texture's mean (the texel / mean tint is 1 on average).
  EXPECT_NEAR(painted->kd.r, 0.4f, 1e-6f);
  EXPECT_NEAR(painted->kd.b, 0.4f, 1e-6f);
  const Texture& t = s.textures[painted->kd_map.id];
  EXPECT_NEAR(t.texel(0, 0, 0, Wrap::clamp, Wrap::clamp).rgb.b, 0.6f, 1e-6f);
  // map_d: a mask with cutoff 0.5; PNG decoded (8-bit, no alpha channel: coverage is its red).
  EXPECT_EQ(leaf->alpha_mode, AlphaMode::mask);
  ASSERT_TRUE(leaf->alpha_map.valid());
  const Texture& m = s.textures[leaf->alpha_map.id];
  EXPECT_NEAR(m.texel(0, 0, 0, Wrap::clamp, Wrap::clamp).rgb.r, 1.0f, 1e-6f);
  EXPECT_NEAR(m.texel(0, 1, 0, Wrap::clamp, Wrap::clamp).rgb.r, 0.0f, 1e-6f);
}

// Tungsten's transparency bsdf: the base bsdf (named or inline) cut out stochastically by its
// alpha, a number or a bitmap read linear as the mean of its channels; an unknown base names
// the key.
TEST(TextureLoading, TungstenTransparencyIsAStochasticCutout) {
  test::TempDir dir;
  Image leaf(2, 1);
  leaf.at(0, 0) = Rgb{0.9f, 0.6f, 0.3f};  // mean 0.6
  leaf.at(1, 0) = Rgb(0.0f);
  write_image(leaf, dir.file("leaf.pfm"));
  const std::string quad = R"({"type": "quad", "transform": {"position": [0, 0, 0]}, "bsdf": )";
  dir.write("scene.json", std::string(R"({"bsdfs": [
      {"name": "green", "type": "lambert", "albedo": [0.1, 0.5, 0.1]},
      {"name": "leaves", "type": "transparency", "base": "green", "alpha": "leaf.pfm"},
      {"name": "veil", "type": "transparency", "base": {"type": "lambert", "albedo": 0.8}, "alpha": 0.25}],
    "primitives": [)") + quad +
                              R"("leaves"}, )" + quad + R"("veil"}]})");
  const Scene s = load_scene(dir.file("scene.json"));
  const Material* leaves = find(s, "leaves");
  const Material* veil = find(s, "veil");
  ASSERT_TRUE(leaves && veil);
  EXPECT_EQ(leaves->alpha_mode, AlphaMode::blend);
  EXPECT_NEAR(leaves->bsdf.albedo.g, 0.5f, 1e-6f);  // the base's material
  ASSERT_TRUE(leaves->alpha_map.valid());
  const Texture& a = s.textures[leaves->alpha_map.id];
  EXPECT_NEAR(a.texel(0, 0, 0, Wrap::clamp, Wrap::clamp).rgb.r, 0.6f, 1e-5f);
  EXPECT_NEAR(a.texel(0, 1, 0, Wrap::clamp, Wrap::clamp).rgb.r, 0.0f, 1e-6f);
  EXPECT_EQ(veil->alpha_mode, AlphaMode::blend);
  EXPECT_FALSE(veil->alpha_map.valid());
  EXPECT_FLOAT_EQ(veil->alpha, 0.25f);
  EXPECT_NEAR(veil->bsdf.albedo.g, 0.8f, 1e-6f);

  dir.write("bad.json", std::string(R"({"bsdfs": [{"name": "x", "type": "transparency", "base": "nowhere"}],
    "primitives": [)") + quad +
                            R"("x"}]})");
  try {
    load_scene(dir.file("bad.json"));
    ADD_FAILURE() << "an unknown base bsdf loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("base"), std::string::npos) << e.what();
  }
}

TEST(TextureLoading, MissingTextureIsAWarningAndKeepsTheColour) {
  test::TempDir dir;
  dir.write("q.mtl", "newmtl m\nKd 0.3 0.3 0.3\nmap_Kd nowhere.png\n");
  dir.write("q.obj", "mtllib q.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3\n");
  const Scene s = load_scene(dir.file("q.obj"));
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_FALSE(s.materials[0].kd_map.valid());
  EXPECT_NEAR(s.materials[0].kd.g, 0.3f, 1e-6f);
}

TEST(TextureLoading, StaircaseLoadsEveryAlbedoTexture) {
  METROLUX_REQUIRE_LARGE_SCENE("staircase_bitterli/scene.json");
  const Scene s = load_scene(test::large_scene_path("staircase_bitterli/scene.json"));
  ASSERT_TRUE(s.mesh.has_uvs());
  // Nine albedo textures (the tenth, BrushedAluminium.jpg, is a bump map): wood floor, stairs,
  // chair, lamp, lampshade, three paintings and the wallpaper.
  std::set<std::string> names;
  for (const char* name : {"WoodFloor", "WoodStairs", "WoodChair", "WoodLamp", "Lampshade", "Painting1", "Painting2",
                           "Painting3", "Wallpaper"}) {
    const Material* m = find(s, name);
    ASSERT_NE(m, nullptr) << name;
    ASSERT_TRUE(m->kd_map.valid()) << name;
    const Texture& t = s.textures[m->kd_map.id];
    EXPECT_GE(t.width(), 256) << name;
    names.insert(t.name());
    // The exact material's albedo is the texture's mean (texel / mean tints it per point).
    EXPECT_NEAR(m->bsdf.albedo.g, t.mean().rgb.g, 1e-5f) << name;
  }
  EXPECT_EQ(names.size(), 9u);
  EXPECT_GT(s.textures.memory_bytes(), 9u * 256 * 256 * 12);
}

}  // namespace
}  // namespace metrolux
