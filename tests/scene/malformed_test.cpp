// Bad inputs: each must throw metrolux::Error whose message names the file and the problem,
// never crash. Inputs are written to a per-test temporary directory.
#include "metrolux/scene/load.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"
#include "support/test_paths.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>

namespace metrolux {
namespace {

using test::TempDir;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

// Loads `path` expecting an Error; checks that the message names `name` and contains one of the
// problem words (case-insensitive).
void expect_error(const std::string& path, const std::string& name, std::initializer_list<const char*> words) {
  try {
    Scene s = load_scene(path);
    ADD_FAILURE() << path << ": expected an Error, loaded " << s.mesh.triangle_count() << " triangles";
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find(name), std::string::npos) << "message does not name " << name << ": " << msg;
    bool any = false;
    for (const char* w : words) any = any || lower(msg).find(w) != std::string::npos;
    EXPECT_TRUE(any) << "message does not describe the problem: " << msg;
  }
}

const char* kQuadObj =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "f 1 2 3\nf 1 3 4\n";

TEST(Malformed, MissingFile) {
  TempDir d;
  expect_error(d.file("nope.obj"), "nope.obj", {"not found"});
  expect_error(d.file("nope.ply"), "nope.ply", {"not found"});
  expect_error(d.file("nope.gltf"), "nope.gltf", {"not found"});
  expect_error(d.file("nope.json"), "nope.json", {"not found"});
}

TEST(Malformed, UnknownExtensionAndName) {
  TempDir d;
  expect_error(d.write("mesh.stl", "solid x\n"), "mesh.stl", {"unknown", "extension"});
  expect_error("no_such_builtin_scene", "no_such_builtin_scene", {"built-in", "no such file"});
}

TEST(Malformed, TruncatedObj) {
  TempDir d;
  // Cut in the middle of the last face line.
  expect_error(d.write("cut.obj", std::string(kQuadObj) + "f 2 3"), "cut.obj", {"truncated", "malformed"});
}

TEST(Malformed, ObjFaceBeyondVertices) {
  TempDir d;
  expect_error(d.write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 7\n"), "range.obj",
               {"truncated", "malformed", "does not exist"});
}

TEST(Malformed, ObjWithMissingMtl) {
  TempDir d;
  std::string path = d.write("box.obj", std::string("mtllib gone.mtl\nusemtl white\n") + kQuadObj);
  expect_error(path, "gone.mtl", {"not found", "missing"});
  expect_error(path, "box.obj", {"not found", "missing"});
}

TEST(Malformed, EmptyFiles) {
  TempDir d;
  expect_error(d.write("empty.obj", ""), "empty.obj", {"no faces", "empty"});
  expect_error(d.write("empty.ply", ""), "empty.ply", {"malformed", "truncated", "empty"});
  expect_error(d.write("empty.gltf", ""), "empty.gltf", {"malformed", "json"});
  expect_error(d.write("empty.json", ""), "empty.json", {"malformed", "json"});
}

TEST(Malformed, AllNanObj) {
  TempDir d;
  // Non-degenerate if tinyobjloader's "nan" -> 0 were kept: (0,0,0) (2,0,0) (0,2,0).
  expect_error(d.write("nan.obj", "v nan nan nan\nv 2 nan 0\nv nan 2 0\nf 1 2 3\n"), "nan.obj", {"no valid triangle"});
  try {
    load_scene(d.file("nan.obj"));
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("1 with NaN"), std::string::npos) << e.what();
  }
}

TEST(Malformed, SomeNanVerticesAreDroppedWithWarning) {
  TempDir d;
  // Face 3 would be a valid triangle (0,0,0) (1,0,0) (0,0,5) if NaN were read as 0.
  std::string path = d.write("partnan.obj", std::string(kQuadObj) + "v 0 NaN 5\nf 1 2 5\n");
  log::reset_warning_count();
  Scene s = load_scene(path);
  EXPECT_EQ(s.mesh.triangle_count(), 2u);  // 3 faces, the NaN one dropped
  EXPECT_GE(log::warning_count(), 1);
}

TEST(Malformed, TruncatedBinaryPly) {
  TempDir d;
  std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";
  std::string body;
  float v[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  body.append(reinterpret_cast<const char*>(v), sizeof(v));
  // Only half of the first face record: the file stops mid-face.
  body.push_back(char(3));
  int32_t idx[1] = {0};
  body.append(reinterpret_cast<const char*>(idx), sizeof(idx));
  expect_error(d.write("cut.ply", header + body), "cut.ply", {"truncated", "malformed"});
}

TEST(Malformed, TruncatedGltfJson) {
  TempDir d;
  std::string text = test::read_all(test::scene_path("gltf/Triangle/Triangle.gltf"));
  ASSERT_GT(text.size(), 100u);
  d.write("simpleTriangle.bin", test::read_all(test::scene_path("gltf/Triangle/simpleTriangle.bin")));
  expect_error(d.write("cut.gltf", text.substr(0, text.size() / 2)), "cut.gltf", {"malformed", "json", "parse"});
}

TEST(Malformed, GltfWithMissingBin) {
  TempDir d;
  std::string text = test::read_all(test::scene_path("gltf/Triangle/Triangle.gltf"));
  std::string path = d.write("tri.gltf", text);
  expect_error(path, "tri.gltf", {"missing", "not found"});
  expect_error(path, "simpleTriangle.bin", {"missing", "not found"});
}

TEST(Malformed, GltfWithTruncatedBin) {
  TempDir d;
  std::string text = test::read_all(test::scene_path("gltf/Triangle/Triangle.gltf"));
  d.write("simpleTriangle.bin", test::read_all(test::scene_path("gltf/Triangle/simpleTriangle.bin")).substr(0, 20));
  expect_error(d.write("tri.gltf", text), "tri.gltf", {"truncated", "malformed", "size", "length"});
}

TEST(Malformed, BadJson) {
  TempDir d;
  std::string path = d.write("bad.json", "{\n  \"meshes\": [\n    {\"file\": \"x.obj\",}\n  ]\n}\n");
  expect_error(path, "bad.json", {"line 3"});
}

TEST(Malformed, JsonNamingMissingMesh) {
  TempDir d;
  std::string path = d.write("scene.json", R"({"meshes": [{"file": "absent.obj"}]})");
  expect_error(path, "scene.json", {"not found"});
  expect_error(path, "absent.obj", {"not found"});
}

TEST(Malformed, JsonWrongTypeNamesKey) {
  TempDir d;
  d.write("quad.obj", kQuadObj);
  expect_error(d.write("a.json", R"({"meshes": [{"file": "quad.obj", "transform": {"scale": "big"}}]})"), "a.json",
               {"meshes[0].transform.scale"});
  expect_error(d.write("b.json", R"({"meshes": [{"file": "quad.obj"}], "camera": {"eye": [0, 0], "target": [0,0,0]}})"),
               "b.json", {"camera.eye"});
  expect_error(d.write("c.json", R"({"meshes": [{"file": "quad.obj"}], "render": ["rays"]})"), "c.json",
               {"render"});  // the values' types: tests/cli/settings_test.cpp
  expect_error(d.write("d.json", R"([1, 2, 3])"), "d.json", {"expected an object"});
}

TEST(Malformed, JsonUnknownKeyWarns) {
  TempDir d;
  d.write("quad.obj", kQuadObj);
  log::reset_warning_count();
  Scene s = load_scene(d.write("s.json", R"({"meshes": [{"file": "quad.obj", "colour": 1}], "lights": []})"));
  EXPECT_EQ(s.mesh.triangle_count(), 2u);
  EXPECT_EQ(log::warning_count(), 2);
}

}  // namespace
}  // namespace metrolux
