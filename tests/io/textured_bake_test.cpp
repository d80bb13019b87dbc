// Textured bakes (io/bake.h, docs/DESIGN.md §8.8): a textured plane under a uniform sky L
// reflects rho(texel) * L at every point, so its light (reflected radiance / patch reflectance)
// is L everywhere, whatever the texture; the bake keeps the mesh's UVs (split at a UV seam), the
// texture as a PNG with texels equal to the texture's, and base colour = kd / mean so that
// base colour x texel x light is the radiance. A glb written and read back by tinygltf carries
// TEXCOORD_0, the image and the sampler.
#include "metrolux/image/formats.h"
#include "metrolux/io/bake.h"
#include "metrolux/solver/solver.h"
#include "metrolux/util/rng.h"
#include "metrolux/world/world.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <filesystem>

namespace metrolux {
namespace {

constexpr float kSky = 1.0f;

// The plane y = 0 over [-1, 1]^2 (front +y) as two quads [-1, 0] and [0, 1] in x that meet at
// x = 0 with a UV seam there: the left quad has u in [0, 0.5], the right one u in [0.5, 1] but
// its own copies of the seam's vertices (same positions, same UVs here, different mesh
// vertices) and, for the test of the split, the right quad's seam vertices at u = 0.75.
Scene textured_plane(const std::vector<float>& grey, int w, int h) {
  Scene s;
  s.name = "textured_plane";
  std::vector<float> rgb;
  for (float g : grey) rgb.insert(rgb.end(), {g, g, g});
  Material m;
  m.name = "textured";
  m.kd_map.id = s.textures.get_or_add("grey", [&] { return Texture("grey.png", w, h, 3, rgb); });
  m.kd_map.wrap_u = m.kd_map.wrap_v = Wrap::clamp;
  m.kd = s.textures[m.kd_map.id].mean().rgb * 0.8f;  // a factor 0.8 on the texture
  s.materials = {m};
  auto quad = [&](float x0, float x1, float u0, float u1) {
    const auto b = static_cast<uint32_t>(s.mesh.positions.size());
    s.mesh.positions.insert(s.mesh.positions.end(), {{x0, 0, -1}, {x1, 0, -1}, {x1, 0, 1}, {x0, 0, 1}});
    s.mesh.uvs.insert(s.mesh.uvs.end(), {{u0, 0}, {u1, 0}, {u1, 1}, {u0, 1}});
    s.mesh.triangles.push_back({b, b + 2, b + 1});
    s.mesh.triangles.push_back({b, b + 3, b + 2});
    s.mesh.material_ids.insert(s.mesh.material_ids.end(), {0u, 0u});
  };
  quad(-1, 0, 0.0f, 0.5f);
  quad(0, 1, 0.75f, 1.0f);  // the seam: u jumps from 0.5 to 0.75 at x = 0
  s.sky = Rgb{kSky};
  return s;
}

std::vector<float> random_grey(int n, uint64_t seed) {
  Rng rng(seed, 0);
  std::vector<float> g(static_cast<size_t>(n));
  for (float& x : g) x = 0.05f + 0.9f * rng.uniform();
  return g;
}

// The bake written as a .glb named `name` in the temporary folder and read back by tinygltf.
void write_and_read_back(const BakeMesh& bake, const std::string& name, tinygltf::Model& model) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / name;
  write_bake(bake, file.string());
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  const bool loaded = loader.LoadBinaryFromFile(&model, &err, &warn, file.string());
  std::filesystem::remove(file);
  ASSERT_TRUE(loaded) << err;
}

TEST(TexturedBake, LightIsTheSkyAndUvsAndTextureAreKept) {
  const std::vector<float> grey = random_grey(8 * 4, 5);
  Scene scene = textured_plane(grey, 8, 4);
  WorldOptions wo;
  wo.tessellation.target_patches = 600;
  World world(std::move(scene), wo);
  SolverOptions so;
  so.rays = 300000;
  so.seed = 4;
  const RadianceState state = solve(world, so);
  const BakeMesh bake = make_bake_mesh(state);

  ASSERT_EQ(bake.textures.size(), 1u);
  const BakeGroup* plane = nullptr;
  for (const BakeGroup& g : bake.groups)
    if (g.name == "textured") plane = &g;
  ASSERT_NE(plane, nullptr);
  ASSERT_EQ(plane->texture, 0);
  EXPECT_NEAR(plane->base_color_factor.g, 0.8f, 1e-5f);
  ASSERT_EQ(plane->uvs.size(), plane->positions.size());
  ASSERT_EQ(plane->light.size(), plane->positions.size());

  // The UVs: u = (x + 1) / 2 on the left quad, 0.75 + (x / 4) on the right one; at x = 0 both.
  size_t seam_left = 0, seam_right = 0;
  for (size_t i = 0; i < plane->uvs.size(); ++i) {
    const Vec3 p = plane->positions[i];
    const Vec2 uv = plane->uvs[i];
    EXPECT_NEAR(uv.y, (p.z + 1) / 2, 1e-5f);
    if (std::abs(p.x) < 1e-6f) {
      seam_left += std::abs(uv.x - 0.5f) < 1e-5f;
      seam_right += std::abs(uv.x - 0.75f) < 1e-5f;
    } else if (p.x < 0) {
      EXPECT_NEAR(uv.x, (p.x + 1) / 2, 1e-5f);
    } else {
      EXPECT_NEAR(uv.x, 0.75f + p.x / 4, 1e-5f);
    }
  }
  // Every seam vertex exists with both UVs, on both sides (no welding across the seam).
  EXPECT_GE(seam_left, 2u);
  EXPECT_EQ(seam_left, seam_right);

  // The light of the front side is the sky (within the solver's noise: each vertex averages a
  // few patches), whatever the texel; the radiance follows the texture, so it varies far more.
  double light_sum = 0, light_sq = 0, rad_sum = 0, rad_sq = 0;
  size_t n = 0;
  for (size_t i = 0; i < plane->positions.size(); ++i) {
    if (!(plane->normals[i].y > 0)) continue;  // front side
    const double l = plane->light[i].g, r = plane->radiance[i].g;
    light_sum += l, light_sq += l * l, rad_sum += r, rad_sq += r * r;
    ++n;
  }
  ASSERT_GT(n, 100u);
  const double light_mean = light_sum / n, rad_mean = rad_sum / n;
  const double light_sd = std::sqrt(std::max(0.0, light_sq / n - light_mean * light_mean));
  const double rad_sd = std::sqrt(std::max(0.0, rad_sq / n - rad_mean * rad_mean));
  EXPECT_NEAR(light_mean, kSky, 0.03 * kSky);
  EXPECT_LT(light_sd / light_mean, 0.5 * rad_sd / rad_mean);

  // Written as glb and read back: TEXCOORD_0, the PNG image (its texels the texture's, sRGB 8
  // bits), a clamp sampler, the base colour factor and texture on the material.
  tinygltf::Model model;
  ASSERT_NO_FATAL_FAILURE(write_and_read_back(bake, "metrolux_textured_bake_test.glb", model));
  ASSERT_EQ(model.images.size(), 1u);
  const tinygltf::Image& image = model.images[0];
  ASSERT_EQ(image.width, 8);
  ASSERT_EQ(image.height, 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x)
      EXPECT_EQ(int(image.image[size_t(image.component) * size_t(y * 8 + x)]),
                int(encode_srgb8(grey[size_t(y * 8 + x)])));
  ASSERT_EQ(model.samplers.size(), 1u);
  EXPECT_EQ(model.samplers[0].wrapS, TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE);
  bool found = false;
  for (const auto& mesh : model.meshes) {
    const auto& prim = mesh.primitives.at(0);
    const auto& mat = model.materials.at(prim.material);
    if (mat.name != "textured") continue;
    found = true;
    EXPECT_TRUE(prim.attributes.count("TEXCOORD_0"));
    EXPECT_EQ(mat.pbrMetallicRoughness.baseColorTexture.index, 0);
    EXPECT_NEAR(mat.pbrMetallicRoughness.baseColorFactor[1], 0.8, 1e-5);
  }
  EXPECT_TRUE(found);
}

// Without textures (BakeOptions::textures unset) the same plane is a vertex-coloured group whose
// COLOR_0 is its radiance, as before.
TEST(TexturedBake, UntexturedOptionKeepsVertexColours) {
  Scene scene = textured_plane(random_grey(8 * 4, 6), 8, 4);
  std::vector<Rgb> front(scene.mesh.triangle_count(), Rgb{0.3f}), back(scene.mesh.triangle_count(), Rgb{0.0f});
  const BakeMesh bake = make_bake_mesh(scene.mesh, scene.materials, front, back);
  ASSERT_EQ(bake.groups.size(), 1u);
  EXPECT_EQ(bake.groups[0].texture, -1);
  EXPECT_TRUE(bake.groups[0].uvs.empty());
  EXPECT_TRUE(bake.textures.empty());
  BakeOptions o;
  o.textures = &scene.textures;
  const BakeMesh textured = make_bake_mesh(scene.mesh, scene.materials, front, back, o);
  ASSERT_EQ(textured.groups[0].texture, 0);
  // With the material's kd + ks as the reflectance: light = 0.3 / kd on the front side.
  EXPECT_NEAR(textured.groups[0].light[0].g, 0.3f / scene.materials[0].kd.g, 1e-4f);
  // The seam splits vertices: 8 front + 8 back (4 corners per quad, none shared across it).
  EXPECT_EQ(textured.groups[0].positions.size(), 16u);
  EXPECT_EQ(bake.groups[0].positions.size(), 12u);  // welded at the seam without textures
}

// A cut-out textured material (an alpha map of its own, mask mode, cutoff 0.4): the glb's texture
// is RGBA with the coverage at each texel centre as its alpha (linear, 8 bits), the material's
// alphaMode is MASK with that cutoff; a BLEND material with a constant alpha keeps RGB texels and
// puts the alpha in baseColorFactor.
TEST(TexturedBake, AlphaMaskIsBakedIntoTheTexture) {
  for (const AlphaMode mode : {AlphaMode::mask, AlphaMode::blend}) {
    Scene scene = textured_plane(random_grey(8 * 4, 6), 8, 4);
    Material& m = scene.materials[0];
    m.alpha_mode = mode;
    m.alpha_cutoff = 0.4f;
    std::vector<float> coverage(8 * 4);
    if (mode == AlphaMode::mask) {  // 2 x 1 alpha texels: 0.2 left, 0.9 right (clamped)
      m.alpha_map.id = scene.textures.get_or_add("alpha", [&] {
        return Texture("alpha.png", 2, 1, 4, {0, 0, 0, 0.2f, 0, 0, 0, 0.9f});
      });
      m.alpha_map.wrap_u = m.alpha_map.wrap_v = Wrap::clamp;
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 8; ++x)  // texel centre u = (x + 0.5) / 8; ramp between u = 1/4 and 3/4
          coverage[size_t(y * 8 + x)] = 0.2f + 0.7f * std::clamp(((x + 0.5f) / 8 - 0.25f) / 0.5f, 0.0f, 1.0f);
    } else {
      m.alpha = 0.6f;
    }
    World world(std::move(scene));
    SolverOptions so;
    so.rays = 50000;
    const BakeMesh bake = make_bake_mesh(solve(world, so));
    tinygltf::Model model;
    ASSERT_NO_FATAL_FAILURE(write_and_read_back(bake, "metrolux_alpha_bake_test.glb", model));
    ASSERT_EQ(model.images.size(), 1u);
    const tinygltf::Image& image = model.images[0];
    const tinygltf::Material* mat = nullptr;
    for (const auto& x : model.materials)
      if (x.name == "textured") mat = &x;
    ASSERT_NE(mat, nullptr);
    if (mode == AlphaMode::mask) {
      EXPECT_EQ(mat->alphaMode, "MASK");
      EXPECT_NEAR(mat->alphaCutoff, 0.4, 1e-6);
      EXPECT_NEAR(mat->pbrMetallicRoughness.baseColorFactor[3], 1.0, 1e-6);
      ASSERT_EQ(image.component, 4);
      for (size_t i = 0; i < coverage.size(); ++i)
        EXPECT_NEAR(image.image[i * 4 + 3] / 255.0, coverage[i], 0.6 / 255) << "texel " << i;
    } else {
      EXPECT_EQ(mat->alphaMode, "BLEND");
      EXPECT_NEAR(mat->pbrMetallicRoughness.baseColorFactor[3], 0.6, 1e-6);
      EXPECT_TRUE(image.component == 3 || (image.component == 4 && image.image[3] == 255));
    }
  }
}

}  // namespace
}  // namespace metrolux
