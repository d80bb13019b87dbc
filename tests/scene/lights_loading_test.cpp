// The lights scene files carry (docs/DESIGN.md §2.6, §2.7): a JSON scene's "sky" object (an
// image file, rotation, scale), "sun" and point/spot "emitters"; glTF KHR_lights_punctual
// (directional -> the sun along the node's -Z, point and spot at the node with the file's cone
// angles); a Tungsten infinite_sphere; and bad values named by file and key.
#include "metrolux/image/image.h"
#include "metrolux/scene/load.h"
#include "metrolux/util/error.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

#include <fstream>

namespace metrolux {
namespace {

using test::TempDir;

void write_square(const TempDir& d) { d.write("sq.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"); }

std::string error_of(const std::string& path) {
  try {
    load_scene(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SceneLights, JsonSkySunAndPointLights) {
  TempDir d;
  write_square(d);
  write_image(Image(8, 4, Rgb{0.5f}), d.file("sky.exr"));
  const std::string path = d.write("scene.json", R"({
    "meshes": [{"file": "sq.obj"}],
    "sky": {"file": "sky.exr", "rotate_deg": 90, "scale": 2},
    "sun": {"direction": [0, 2, 0], "irradiance": [3, 2, 1], "diameter_deg": 1},
    "emitters": [{"type": "point", "position": [0, 1, 0], "intensity": 5},
                 {"type": "spot", "position": [0, 2, 0], "direction": [0, -1, 0], "intensity": [1, 2, 3],
                  "outer_deg": 30, "inner_deg": 10}]
  })");
  const Scene s = load_scene(path);
  ASSERT_TRUE(s.sky_image);
  EXPECT_EQ(s.sky_image->width, 8);
  EXPECT_EQ(s.sky_rotate_deg, 90.0f);
  EXPECT_EQ(s.sky_scale, 2.0f);
  ASSERT_TRUE(s.sun);
  EXPECT_EQ(s.sun->toward.y, 2.0f);  // normalised when the environment is made
  EXPECT_EQ(s.sun->irradiance.g, 2.0f);
  EXPECT_EQ(s.sun->diameter_deg, 1.0f);
  ASSERT_EQ(s.point_lights.size(), 2u);
  EXPECT_FALSE(s.point_lights[0].spot);
  EXPECT_EQ(s.point_lights[0].intensity.r, 5.0f);
  EXPECT_TRUE(s.point_lights[1].spot);
  EXPECT_EQ(s.point_lights[1].outer_deg, 30.0f);
  EXPECT_EQ(s.point_lights[1].axis.y, -1.0f);
}

TEST(SceneLights, JsonBadLightsNameTheKey) {
  TempDir d;
  write_square(d);
  const auto scene = [&](const std::string& extra) {
    return d.write("bad.json", R"({"meshes": [{"file": "sq.obj"}], )" + extra + "}");
  };
  EXPECT_NE(error_of(scene(R"("sky": {"file": "missing.exr"})")).find("sky.file"), std::string::npos);
  EXPECT_NE(error_of(scene(R"("sky": {"file": "sky.png"})")).find("sky.file"), std::string::npos);
  EXPECT_NE(error_of(scene(R"("sun": {"direction": [0, 0, 0], "irradiance": 1})")).find("sun.direction"),
            std::string::npos);
  EXPECT_NE(error_of(scene(R"("sun": {"direction": [0, 1, 0]})")).find("sun"), std::string::npos);
  EXPECT_NE(error_of(scene(R"("emitters": [{"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0],
                                            "intensity": 1, "outer_deg": 10, "inner_deg": 20}])"))
                .find("emitters[0]"),
            std::string::npos);
  EXPECT_NE(error_of(scene(R"("emitters": [{"type": "lamp"}])")).find("emitters[0].type"), std::string::npos);
}

TEST(SceneLights, GltfPunctualLights) {
  TempDir d;
  // One triangle; a directional light turned to point along -Y (the node's -Z), a point light
  // at (1, 2, 3), a spot at (0, 3, 0) pointing down with cone angles 0.2 and 0.5 rad.
  const std::string path =
      d.write("lights.gltf", R"({"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_lights_punctual"],
    "extensions": {"KHR_lights_punctual": {"lights": [
      {"type": "directional", "color": [1, 0.5, 0.25], "intensity": 4},
      {"type": "point", "intensity": 10, "name": "bulb"},
      {"type": "spot", "intensity": 5, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}]}},
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAAAAAAIA/"}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 0, 1]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "nodes": [{"mesh": 0},
      {"extensions": {"KHR_lights_punctual": {"light": 0}}, "rotation": [-0.7071068, 0, 0, 0.7071068]},
      {"extensions": {"KHR_lights_punctual": {"light": 1}}, "translation": [1, 2, 3]},
      {"extensions": {"KHR_lights_punctual": {"light": 2}}, "translation": [0, 3, 0], "rotation": [-0.7071068, 0, 0, 0.7071068]}],
    "scenes": [{"nodes": [0, 1, 2, 3]}], "scene": 0})");
  const Scene s = load_scene(path);
  ASSERT_TRUE(s.sun);
  // The light shines along the node's -Z turned by -90 degrees about X: -Y; toward the sun: +Y.
  EXPECT_NEAR(s.sun->toward.y, 1.0f, 1e-5f);
  EXPECT_NEAR(s.sun->irradiance.g, 2.0f, 1e-6f);
  ASSERT_EQ(s.point_lights.size(), 2u);
  EXPECT_FALSE(s.point_lights[0].spot);
  EXPECT_NEAR(s.point_lights[0].position.z, 3.0f, 1e-6f);
  EXPECT_EQ(s.point_lights[0].intensity.r, 10.0f);
  const PointLight& spot = s.point_lights[1];
  EXPECT_TRUE(spot.spot);
  EXPECT_NEAR(spot.axis.y, -1.0f, 1e-5f);
  EXPECT_NEAR(spot.inner_deg, 0.2f * 180.0f / kPi, 1e-3f);
  EXPECT_NEAR(spot.outer_deg, 0.5f * 180.0f / kPi, 1e-3f);
}

TEST(SceneLights, TungstenInfiniteSphere) {
  TempDir d;
  write_square(d);
  const std::string path = d.write("t.json", R"({"bsdfs": [{"name": "w", "type": "lambert", "albedo": 0.5}],
    "primitives": [{"type": "mesh", "file": "sq.obj", "bsdf": "w"},
                   {"type": "infinite_sphere", "emission": [0.5, 0.6, 0.7], "transform": {"rotation": [0, 45, 0]}}]})");
  const Scene s = load_scene(path);
  ASSERT_TRUE(s.sky);
  EXPECT_EQ(s.sky->b, 0.7f);
  EXPECT_EQ(s.sky_rotate_deg, 45.0f);
}

}  // namespace
}  // namespace metrolux
