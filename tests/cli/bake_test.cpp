// `metrolux render --bake`: engine-ready glTF / PLY bakes, read back by tinygltf and assimp,
// checked by the Khronos glTF Validator (tools/validate_gltf.js, installed by scripts/setup.sh),
// and identical in topology across seeds.
#include "run_cli.h"

#include "metrolux/image/formats.h"
#include "metrolux/scene/load.h"
#include "metrolux/world/world.h"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>
#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include <cmath>
#include <cstdio>
#include <set>

namespace metrolux {
namespace {

using test::run_metrolux;

test::CliResult bake(const std::string& scene, const std::string& out, uint64_t seed, const std::string& image,
                     std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"render",  scene, "--rays",   "30000", "--seed", std::to_string(seed),
                                   "--width", "8",   "--height", "8",     "--spp",  "1",
                                   "-o",      image, "--bake",   out,     "-q"};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_metrolux(args);
}

tinygltf::Model load_gltf(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = path.size() > 4 && path.substr(path.size() - 4) == ".glb";
  bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                   : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  EXPECT_TRUE(ok) << path << ": " << err;
  return model;
}

template <typename T>
std::vector<T> accessor_data(const tinygltf::Model& model, int accessor, int components) {
  const auto& a = model.accessors.at(accessor);
  const auto& view = model.bufferViews.at(a.bufferView);
  const auto* p =
      reinterpret_cast<const T*>(model.buffers.at(view.buffer).data.data() + view.byteOffset + a.byteOffset);
  return std::vector<T>(p, p + a.count * components);
}

// Runs the Khronos validator on a file: its JSON report line (errors, warnings, messages).
nlohmann::json validate(const std::string& file) {
  const std::string script = std::string(METROLUX_SOURCE_DIR) + "/tools/validate_gltf.js";
  const std::string module = std::string(METROLUX_SOURCE_DIR) + "/tools/node_modules/gltf-validator";
  if (!std::filesystem::exists(module)) {
    ADD_FAILURE() << "the glTF validator is not installed (" << module << "): run scripts/setup.sh";
    return {};
  }
  const std::string command = "node '" + script + "' '" + file + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) {
    ADD_FAILURE() << "cannot run " << command;
    return {};
  }
  std::string output;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  pclose(pipe);
  try {
    return nlohmann::json::parse(output);
  } catch (const std::exception&) {
    ADD_FAILURE() << "validator output is not JSON: " << output;
    return {};
  }
}

// The glb and the gltf of the built-in Cornell box: 0 errors and 0 warnings from the validator;
// one node per material, named after it; POSITION, NORMAL, COLOR_0 in [0,1], _RADIANCE >= 0; the
// exposure recorded; COLOR_0 = min(1, _RADIANCE * 2^exposure).
TEST(CliBake, GltfIsValidAndEngineReady) {
  auto dir = test::temp_dir_for_test();
  const Scene scene = load_scene("cornell");
  for (const char* name : {"bake.glb", "bake.gltf"}) {
    const std::string path = (dir / name).string();
    auto r = bake("cornell", path, 1, (dir / "img.exr").string(), {"--exposure", "-1"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto report = validate(path);
    ASSERT_TRUE(report.is_object());
    EXPECT_EQ(report["errors"], 0) << report.dump(1);
    EXPECT_EQ(report["warnings"], 0) << report.dump(1);

    const tinygltf::Model model = load_gltf(path);
    const auto& info = model.asset.extras.Get("metrolux");
    ASSERT_TRUE(info.IsObject());
    EXPECT_DOUBLE_EQ(info.Get("exposure_stops").GetNumberAsDouble(), -1.0);
    EXPECT_DOUBLE_EQ(info.Get("radiance_scale").GetNumberAsDouble(), 0.5);
    EXPECT_DOUBLE_EQ(info.Get("metres_per_scene_unit").GetNumberAsDouble(), 1.0);
    std::set<std::string> used;
    for (uint32_t id : scene.mesh.material_ids) used.insert(scene.materials[id].name);
    ASSERT_EQ(model.nodes.size(), used.size());
    double clipped_max = 0, lit = 0;
    for (const auto& node : model.nodes) {
      EXPECT_TRUE(used.count(node.name)) << node.name;
      const auto& mesh = model.meshes.at(node.mesh);
      EXPECT_EQ(mesh.name, node.name);
      const auto& prim = mesh.primitives.at(0);
      EXPECT_EQ(model.materials.at(prim.material).name, node.name);
      EXPECT_TRUE(model.materials.at(prim.material).extensions.count("KHR_materials_unlit"));
      EXPECT_FALSE(model.materials.at(prim.material).doubleSided);
      for (const char* attribute : {"POSITION", "NORMAL", "COLOR_0", "_RADIANCE"})
        ASSERT_TRUE(prim.attributes.count(attribute)) << attribute;
      const auto color = accessor_data<float>(model, prim.attributes.at("COLOR_0"), 3);
      const auto radiance = accessor_data<float>(model, prim.attributes.at("_RADIANCE"), 3);
      ASSERT_EQ(color.size(), radiance.size());
      for (size_t k = 0; k < color.size(); ++k) {
        ASSERT_GE(color[k], 0.0f);
        ASSERT_LE(color[k], 1.0f);
        ASSERT_TRUE(std::isfinite(radiance[k]) && radiance[k] >= 0.0f);
        EXPECT_FLOAT_EQ(color[k], std::min(1.0f, 0.5f * radiance[k]));
        clipped_max = std::max(clipped_max, double(radiance[k]));
        lit += color[k];
      }
    }
    EXPECT_GT(lit, 0.0);
    EXPECT_GT(clipped_max, 2.0);  // the light's HDR value survives in _RADIANCE
  }
}

// Different seeds (and so different light on every patch) give the same mesh: same nodes, same
// positions and indices, bit for bit; only the colours differ.
TEST(CliBake, TopologyIsIdenticalAcrossSeeds) {
  auto dir = test::temp_dir_for_test();
  const std::string a = (dir / "a.glb").string(), b = (dir / "b.glb").string();
  for (auto [path, seed] : {std::pair{a, 1}, std::pair{b, 2}}) {
    auto r = bake("cornell", path, seed, (dir / "img.exr").string(), {"--patches", "3000"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto ma = load_gltf(a), mb = load_gltf(b);
  ASSERT_EQ(ma.nodes.size(), mb.nodes.size());
  bool colours_differ = false;
  for (size_t n = 0; n < ma.nodes.size(); ++n) {
    EXPECT_EQ(ma.nodes[n].name, mb.nodes[n].name);
    const auto& pa = ma.meshes[ma.nodes[n].mesh].primitives[0];
    const auto& pb = mb.meshes[mb.nodes[n].mesh].primitives[0];
    EXPECT_EQ(accessor_data<float>(ma, pa.attributes.at("POSITION"), 3),
              accessor_data<float>(mb, pb.attributes.at("POSITION"), 3));
    EXPECT_EQ(accessor_data<uint32_t>(ma, pa.indices, 1), accessor_data<uint32_t>(mb, pb.indices, 1));
    colours_differ = colours_differ || accessor_data<float>(ma, pa.attributes.at("_RADIANCE"), 3) !=
                                           accessor_data<float>(mb, pb.attributes.at("_RADIANCE"), 3);
  }
  EXPECT_TRUE(colours_differ);  // the seeds did change the solution
}

// The PLY: same vertices and faces as the glb, colours as uchar sRGB of COLOR_0 (what Blender and
// MeshLab read), the HDR radiance as float properties; --scale multiplies the positions.
TEST(CliBake, PlyMatchesTheGlbWithSrgbColours) {
  auto dir = test::temp_dir_for_test();
  const std::string ply = (dir / "bake.ply").string(), glb = (dir / "bake.glb").string();
  for (const auto& path : {ply, glb}) {
    auto r = bake("cornell", path, 3, (dir / "img.exr").string(), {"--scale", "0.5", "--patches", "0"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto model = load_gltf(glb);
  std::vector<float> positions, colors;
  size_t triangles = 0;
  for (const auto& node : model.nodes) {
    const auto& prim = model.meshes[node.mesh].primitives[0];
    auto p = accessor_data<float>(model, prim.attributes.at("POSITION"), 3);
    auto c = accessor_data<float>(model, prim.attributes.at("COLOR_0"), 3);
    positions.insert(positions.end(), p.begin(), p.end());
    colors.insert(colors.end(), c.begin(), c.end());
    triangles += model.accessors[prim.indices].count / 3;
  }
  Assimp::Importer importer;
  const aiScene* as = importer.ReadFile(ply, 0);
  ASSERT_NE(as, nullptr) << importer.GetErrorString();
  ASSERT_EQ(as->mNumMeshes, 1u);
  const aiMesh* pm = as->mMeshes[0];
  ASSERT_TRUE(pm->HasVertexColors(0));
  ASSERT_EQ(pm->mNumVertices * 3, positions.size());
  EXPECT_EQ(pm->mNumFaces, triangles);
  const Scene scene = load_scene("cornell");
  EXPECT_EQ(triangles, 2 * scene.mesh.triangle_count());  // both sides, --patches 0
  const Bounds bounds = bounds_of(scene.mesh);
  for (unsigned v = 0; v < pm->mNumVertices; ++v) {
    EXPECT_FLOAT_EQ(pm->mVertices[v].x, positions[3 * v]);
    EXPECT_LE(std::abs(pm->mVertices[v].y), 0.5f * max_abs_component(bounds.hi) + 1e-5f);
    EXPECT_NEAR(pm->mColors[0][v].r, encode_srgb8(colors[3 * v]) / 255.0f, 1e-6f);
    EXPECT_NEAR(pm->mColors[0][v].b, encode_srgb8(colors[3 * v + 2]) / 255.0f, 1e-6f);
  }
  const std::string header = test::read_text(ply).substr(0, 2000);
  EXPECT_NE(header.find("property float radiance_r"), std::string::npos);
  EXPECT_NE(header.find("comment metres_per_scene_unit 0.5"), std::string::npos);
}

// A bake of a shared OBJ with several materials validates too.
TEST(CliBake, SharedObjSceneValidates) {
  const std::string scene = std::string(METROLUX_SCENES_DIR) + "/cornell_box_mcguire/CornellBox-Original.obj";
  ASSERT_TRUE(std::filesystem::exists(scene)) << scene;
  auto dir = test::temp_dir_for_test();
  const std::string glb = (dir / "original.glb").string();
  auto r = bake(scene, glb, 1, (dir / "img.exr").string(), {"--patches", "2000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = validate(glb);
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["errors"], 0) << report.dump(1);
  EXPECT_GT(load_gltf(glb).nodes.size(), 3u);
}

// A bare mesh under --sky: the bake holds the mesh only (the sky enclosure is lighting, not
// geometry), lit, and validates.
TEST(CliBake, SkyIsNotBaked) {
  auto dir = test::temp_dir_for_test();
  const std::string glb = (dir / "bunny.glb").string();
  auto r = bake(std::string(METROLUX_SCENES_DIR) + "/stanford_bunny/bun_zipper_res4.ply", glb, 1,
                (dir / "img.exr").string(), {"--sky", "1,1,1", "--no-image", "--patches", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto model = load_gltf(glb);
  ASSERT_EQ(model.nodes.size(), 1u);
  EXPECT_NE(model.nodes[0].name, "sky");
  const auto& prim = model.meshes[0].primitives[0];
  const auto radiance = accessor_data<float>(model, prim.attributes.at("_RADIANCE"), 3);
  // Both sides of every patch of the bunny's world (without the sky: --patches 0 by default).
  const World world(load_scene(std::string(METROLUX_SCENES_DIR) + "/stanford_bunny/bun_zipper_res4.ply"));
  EXPECT_EQ(model.accessors[prim.indices].count / 3, 2 * world.patch_count());
  double sum = 0;
  for (float v : radiance) sum += v;
  EXPECT_GT(sum / radiance.size(), 0.2);  // kd 0.75 under L = 1: outer sides up to 0.75, inner ones dimmer
  EXPECT_EQ(validate(glb)["errors"], 0);
}

// --no-image: the solve and the bake only; no image file is written, the bake is the same as with
// the image pass (the image pass does not change the solution).
TEST(CliBake, NoImageWritesOnlyTheBake) {
  auto dir = test::temp_dir_for_test();
  const std::string with = (dir / "with.glb").string(), without = (dir / "without.glb").string();
  const std::string image = (dir / "img.exr").string(), none = (dir / "none.exr").string();
  ASSERT_EQ(bake("cornell", with, 5, image).exit_code, 0);
  auto r = bake("cornell", without, 5, none, {"--no-image"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(none));
  EXPECT_EQ(test::read_text(with), test::read_text(without));
  // `metrolux bake SCENE OUT [render options]` is the same bake-only run.
  const std::string command = (dir / "command.glb").string();
  auto c = run_metrolux({"bake", "cornell", command, "--rays", "30000", "--seed", "5", "--width", "8", "--height", "8",
                         "--spp", "1", "-q"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(test::read_text(command), test::read_text(without));
  EXPECT_EQ(run_metrolux({"bake", "cornell"}).exit_code, 2);
  auto bad = run_metrolux({"render", "--no-image", "-o", none});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--bake"), std::string::npos) << bad.err;
}

// A textured glTF (the Khronos BoxTextured sample) under a sky: the bake keeps the texture (one
// PNG image, TEXCOORD_0 on the textured primitive), 0 errors and 0 warnings from the validator,
// and the textured primitive's COLOR_0 is the light (radiance / reflectance), above the radiance.
TEST(CliBake, TexturedGltfKeepsItsTexture) {
  auto dir = test::temp_dir_for_test();
  const std::string glb = (dir / "box.glb").string();
  auto r = bake(std::string(METROLUX_SCENES_DIR) + "/gltf/BoxTextured/BoxTextured.gltf", glb, 1,
                (dir / "img.exr").string(), {"--sky", "1,1,1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = validate(glb);
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["errors"], 0) << report.dump(1);
  EXPECT_EQ(report["warnings"], 0) << report.dump(1);
  const tinygltf::Model model = load_gltf(glb);
  ASSERT_EQ(model.images.size(), 1u);
  EXPECT_EQ(model.images[0].width, 211);  // CesiumLogoFlat.png, 211 x 211
  EXPECT_FALSE(model.images[0].image.empty());
  size_t textured = 0;
  for (const auto& mesh : model.meshes) {
    const auto& prim = mesh.primitives.at(0);
    if (!prim.attributes.count("TEXCOORD_0")) continue;
    ++textured;
    EXPECT_EQ(model.materials.at(prim.material).pbrMetallicRoughness.baseColorTexture.index, 0);
    const auto color = accessor_data<float>(model, prim.attributes.at("COLOR_0"), 3);
    const auto radiance = accessor_data<float>(model, prim.attributes.at("_RADIANCE"), 3);
    const auto uv = accessor_data<float>(model, prim.attributes.at("TEXCOORD_0"), 2);
    ASSERT_EQ(uv.size() / 2, color.size() / 3);
    double light = 0, rad = 0;
    for (size_t k = 0; k < color.size(); ++k) light += color[k], rad += radiance[k];
    EXPECT_GT(light, 1.2 * rad);  // light = radiance / reflectance (< 1)
  }
  EXPECT_EQ(textured, 1u);
}

}  // namespace
}  // namespace metrolux
