// Built-in scenes: the registry, the Cornell box and the analytic enclosures. The room is in
// builtin_room.cpp.
#include "metrolux/scene/builtin.h"
#include "metrolux/scene/builtin_scenes.h"
#include "metrolux/scene/shape_builder.h"
#include "metrolux/util/error.h"

#include <fmt/format.h>

#include <functional>
#include <utility>

namespace metrolux {
namespace {

using Maker = Scene (*)();
Scene window_room_defaults() { return builtin::window_room(); }
Scene window_room_portal() { return builtin::window_room({.portal = true}); }
const std::vector<std::pair<std::string, Maker>>& registry() {
  static const std::vector<std::pair<std::string, Maker>> makers = {
      {"cornell", builtin::cornell},
      {"room", builtin::room},
      {"furnace", builtin::furnace},
      {"furnace_lshape", builtin::furnace_lshape},
      {"furnace_sphere", builtin::furnace_sphere},
      {"window_room", window_room_defaults},
      {"window_room_portal", window_room_portal},
  };
  return makers;
}

}  // namespace

std::vector<std::string> builtin_scene_names() {
  std::vector<std::string> names;
  for (const auto& [name, maker] : registry()) names.push_back(name);
  return names;
}

bool is_builtin_scene(const std::string& name) {
  for (const auto& [n, maker] : registry())
    if (n == name) return true;
  return false;
}

Scene make_builtin_scene(const std::string& name) {
  for (const auto& [n, maker] : registry())
    if (n == name) {
      Scene scene = maker();
      scene.name = name;
      scene.settings.file = name;
      return scene;
    }
  fail("unknown built-in scene '{}' (known: {})", name, fmt::join(builtin_scene_names(), ", "));
}

namespace builtin {

// ---------------------------------------------------------------------------------------------
// Cornell box. Geometry: https://www.graphics.cornell.edu/online/box/data.html (mm). The light
// is the published 130 x 105 mm quad, moved from y = 548.8 to 548.7 so that it sits just below
// the (whole) ceiling and faces down. Camera: the published one (eye (278, 273, -800), looking
// along +z, 35 mm focal length, 25 mm film: vertical fov 2 atan(12.5/35) = 39.3 degrees).
// Reflectances: RGB reductions of the measured spectra as used by PBRT/Mitsuba scenes. Emitted
// radiance (17, 12, 4): the PBRT-v3/Mitsuba and McGuire-archive value (its luminance ~12.8);
// radiance does not depend on the mm units, emitted power in the summary is per mm^2.
Scene cornell() {
  Scene scene;
  scene.materials = {
      {.name = "white", .kd = {0.725f, 0.71f, 0.68f}},
      {.name = "red", .kd = {0.63f, 0.065f, 0.05f}},
      {.name = "green", .kd = {0.14f, 0.45f, 0.091f}},
      {.name = "light", .kd = {0.78f, 0.78f, 0.78f}, .Le = {17.0f, 12.0f, 4.0f}},
  };
  enum : uint32_t { kWhite, kRed, kGreen, kLight };
  shapes::MeshBuilder b(false);
  const Vec3 room_center{278, 274.4f, 279.6f};
  auto wall = [&](Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t m) {
    Vec3 c = (p0 + p1 + p2 + p3) * 0.25f;
    b.quad(p0, p1, p2, p3, m, room_center - c);  // facing into the box
  };
  wall({552.8f, 0, 0}, {0, 0, 0}, {0, 0, 559.2f}, {549.6f, 0, 559.2f}, kWhite);                   // floor
  wall({556, 548.8f, 0}, {556, 548.8f, 559.2f}, {0, 548.8f, 559.2f}, {0, 548.8f, 0}, kWhite);     // ceiling
  wall({549.6f, 0, 559.2f}, {0, 0, 559.2f}, {0, 548.8f, 559.2f}, {556, 548.8f, 559.2f}, kWhite);  // back
  wall({0, 0, 559.2f}, {0, 0, 0}, {0, 548.8f, 0}, {0, 548.8f, 559.2f}, kGreen);                   // right (x = 0)
  wall({552.8f, 0, 0}, {549.6f, 0, 559.2f}, {556, 548.8f, 559.2f}, {556, 548.8f, 0}, kRed);       // left (x ~ 556)
  b.quad({343, 548.7f, 227}, {343, 548.7f, 332}, {213, 548.7f, 332}, {213, 548.7f, 227}, kLight, {0, -1, 0});

  // Blocks: top and four sides (they stand on the floor: no bottom), facing out of the block.
  auto block = [&](const Vec3 top[4], const std::array<std::array<Vec3, 4>, 4>& sides) {
    Vec3 c = (top[0] + top[1] + top[2] + top[3]) * 0.25f;
    c.y *= 0.5f;
    b.quad(top[0], top[1], top[2], top[3], kWhite, {0, 1, 0});
    for (const auto& s : sides) b.quad(s[0], s[1], s[2], s[3], kWhite, (s[0] + s[1] + s[2] + s[3]) * 0.25f - c);
  };
  const Vec3 short_top[4] = {{130, 165, 65}, {82, 165, 225}, {240, 165, 272}, {290, 165, 114}};
  block(short_top, {{{{{290, 0, 114}, {290, 165, 114}, {240, 165, 272}, {240, 0, 272}}},
                     {{{130, 0, 65}, {130, 165, 65}, {290, 165, 114}, {290, 0, 114}}},
                     {{{82, 0, 225}, {82, 165, 225}, {130, 165, 65}, {130, 0, 65}}},
                     {{{240, 0, 272}, {240, 165, 272}, {82, 165, 225}, {82, 0, 225}}}}});
  const Vec3 tall_top[4] = {{423, 330, 247}, {265, 330, 296}, {314, 330, 456}, {472, 330, 406}};
  block(tall_top, {{{{{423, 0, 247}, {423, 330, 247}, {472, 330, 406}, {472, 0, 406}}},
                    {{{472, 0, 406}, {472, 330, 406}, {314, 330, 456}, {314, 0, 456}}},
                    {{{314, 0, 456}, {314, 330, 456}, {265, 330, 296}, {265, 0, 296}}},
                    {{{265, 0, 296}, {265, 330, 296}, {423, 330, 247}, {423, 0, 247}}}}});
  scene.mesh = b.take();
  scene.camera.eye = {278, 273, -800};
  scene.camera.target = {278, 273, 0};
  scene.camera.up = {0, 1, 0};
  scene.camera.fov_y_deg = 2.0f * std::atan(12.5f / 35.0f) * 180.0f / kPi;
  scene.camera.width = scene.camera.height = 512;
  scene.has_camera = true;
  // The box is 32 big quads as built: --patches auto (the default) splits them to the budget.
  return scene;
}

// ---------------------------------------------------------------------------------------------
// Analytic enclosures (tests): closed, all faces inward, kd = 0.5, ks = 0.
Scene furnace() {
  Scene scene;
  scene.materials = {{.name = "furnace", .kd = Rgb{0.5f}, .Le = Rgb{1.0f}}};
  shapes::MeshBuilder b(false);
  b.voxel_boundary(
      {0, 1}, {0, 1}, {0, 1}, [](int, int, int) { return true; }, 6, true, [](Vec3, Vec3) { return 0u; });
  scene.mesh = b.take();
  scene.camera.eye = {0.5f, 0.5f, 0.05f};
  scene.camera.target = {0.5f, 0.5f, 1.0f};
  scene.camera.fov_y_deg = 90.0f;
  scene.camera.width = scene.camera.height = 256;
  scene.has_camera = true;
  return scene;
}

Scene furnace_lshape() {
  Scene scene;
  scene.materials = {
      {.name = "dark", .kd = Rgb{0.5f}},
      {.name = "floor_emitter", .kd = Rgb{0.5f}, .Le = Rgb{1.0f}},
      {.name = "end_wall_emitter", .kd = Rgb{0.5f}, .Le = Rgb{2.0f}},
  };
  shapes::MeshBuilder b(false);
  // Cells (0,0,0), (1,0,0), (0,0,1) of a 2 x 1 x 2 grid: an L seen from above.
  b.voxel_boundary(
      {0, 1, 2}, {0, 1}, {0, 1, 2}, [](int i, int, int k) { return !(i == 1 && k == 1); }, 4, true,
      [](Vec3 center, Vec3 n) -> uint32_t {
        if (n.y > 0.5f) return 1;                      // floor, facing up
        if (n.x < -0.5f && center.x > 1.5f) return 2;  // end wall at x = 2
        return 0;
      });
  scene.mesh = b.take();
  scene.camera.eye = {0.5f, 0.5f, 1.95f};
  scene.camera.target = {1.5f, 0.4f, 0.5f};
  scene.camera.fov_y_deg = 70.0f;
  scene.camera.width = scene.camera.height = 256;
  scene.has_camera = true;
  return scene;
}

Scene furnace_sphere() {
  Scene scene;
  scene.materials = {
      {.name = "dark", .kd = Rgb{0.5f}},
      {.name = "cap_emitter", .kd = Rgb{0.5f}, .Le = Rgb{1.0f}},
  };
  shapes::MeshBuilder b(false);
  b.icosphere({0, 0, 0}, 1.0f, 3, true, [](Vec3 c) { return c.y > 0.5f ? 1u : 0u; });
  scene.mesh = b.take();
  scene.camera.eye = {0, 0, 0};
  scene.camera.target = {0, 0, 1};
  scene.camera.fov_y_deg = 90.0f;
  scene.camera.width = scene.camera.height = 256;
  scene.has_camera = true;
  return scene;
}

}  // namespace builtin
}  // namespace metrolux
