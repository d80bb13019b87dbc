// Light sources added to bare meshes (scene/lights.h): quad lights, the sky, the checks that
// explain a scene that cannot be lit, and the JSON scene's "sky".
#include "metrolux/scene/lights.h"
#include "metrolux/scene/load.h"
#include "metrolux/util/error.h"
#include "temp_dir.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

// A unit floor at y = 0 (winding normal +y), grey.
Scene floor_scene() {
  Scene s;
  s.name = "floor";
  s.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}};
  s.mesh.triangles = {{0, 2, 1}, {0, 3, 2}};
  s.mesh.material_ids = {0, 0};
  Material m;
  m.name = "grey";
  s.materials = {m};
  return s;
}

std::string error_of(const Scene& s) {
  try {
    check_scene_lighting(s);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Lights, QuadLightEmitsTowardE1CrossE2) {
  Scene s = floor_scene();
  const uint32_t id = add_quad_light(s, {0, 2, 0}, {1, 0, 0}, {0, 0, 1}, Rgb{3.0f}, "lamp");
  ASSERT_EQ(s.mesh.triangle_count(), 4u);
  EXPECT_EQ(s.materials[id].name, "lamp");
  EXPECT_EQ(s.materials[id].Le.g, 3.0f);
  EXPECT_FALSE(max_component(s.materials[id].kd) > 0);
  for (size_t t = 2; t < 4; ++t) {
    EXPECT_EQ(s.mesh.material_ids[t], id);
    EXPECT_LT(normalize(s.mesh.cross_normal(t)).y, -0.999f);  // (1,0,0) x (0,0,1) = (0,-1,0)
  }
  EXPECT_THROW(add_quad_light(s, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}, Rgb{1.0f}, "flat"), Error);
  EXPECT_THROW(add_quad_light(s, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, Rgb{-1.0f}, "negative"), Error);
}

TEST(Lights, NoEmitterErrorSaysHowToAddOne) {
  const std::string e = error_of(floor_scene());
  EXPECT_NE(e.find("no emitter"), std::string::npos) << e;
  EXPECT_NE(e.find("--sky"), std::string::npos) << e;
  EXPECT_NE(e.find("--light"), std::string::npos) << e;
  Scene with_sky = floor_scene();
  with_sky.sky = Rgb{1.0f};
  EXPECT_EQ(error_of(with_sky), "");
}

TEST(Lights, EmitterFacingAwayIsNamed) {
  Scene down = floor_scene();  // the lamp above the floor, emitting down onto it
  add_quad_light(down, {0, 2, 0}, {1, 0, 0}, {0, 0, 1}, Rgb{1.0f}, "down");
  EXPECT_TRUE(emitters_facing_away(down).empty());
  EXPECT_EQ(error_of(down), "");
  Scene up = floor_scene();  // the same lamp emitting up, into nothing
  add_quad_light(up, {0, 2, 0}, {0, 0, 1}, {1, 0, 0}, Rgb{1.0f}, "up");
  ASSERT_EQ(emitters_facing_away(up), std::vector<std::string>{"up"});
  const std::string e = error_of(up);
  EXPECT_NE(e.find("faces away"), std::string::npos) << e;
  EXPECT_NE(e.find("'up'"), std::string::npos) << e;
  // Two-sided, it lights the floor with its back side.
  Scene two = floor_scene();
  add_quad_light(two, {0, 2, 0}, {0, 0, 1}, {1, 0, 0}, Rgb{1.0f}, "two", /*two_sided=*/true);
  EXPECT_TRUE(emitters_facing_away(two).empty());
  // One good emitter and one facing away: a warning, not an error.
  add_quad_light(down, {0, 3, 0}, {0, 0, 1}, {1, 0, 0}, Rgb{1.0f}, "up");
  EXPECT_EQ(emitters_facing_away(down), std::vector<std::string>{"up"});
  EXPECT_EQ(error_of(down), "");
}

TEST(Lights, JsonSkyKey) {
  test::TempDir d;
  d.write("sq.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  const Scene s = load_scene(d.write("s.json", R"({"meshes": [{"file": "sq.obj"}], "sky": [0.5, 1, 2]})"));
  ASSERT_TRUE(s.sky.has_value());
  EXPECT_EQ(s.sky->b, 2.0f);
  EXPECT_EQ(s.mesh.triangle_count(), 2u);  // the enclosure is added when the world is built
  EXPECT_THROW(load_scene(d.write("bad.json", R"({"meshes": [{"file": "sq.obj"}], "sky": [0, 0, 0]})")), Error);
}

}  // namespace
}  // namespace metrolux
