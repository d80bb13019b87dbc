// The "window_room" built-in: a room lit only by a uniform sky through a window opening (no
// glass, no lamp), the daylight interior of docs/DESIGN.md §4.1. All the light is indirect and
// enters through the opening; the window wall is behind the camera.
//
// Metres, y up. Room [0,4] x [0,2.8] x [0,5], single-quad floor, ceiling and walls (winding
// into the room), the window in the wall z = 0, centred in x, 4:3, its sill at 0.9 m (lower if
// the opening is tall). Two ways the window wall meets the rest (WindowRoomOptions):
//   joined         one ring of 8 triangles around the opening, sharing the room's corner
//                  edges: the shell is one surface whose only boundary is the opening's rim;
//   t_junctions    four rectangles (left and right full height, sill and lintel between them):
//                  their edges end on the floor's, ceiling's and the side pieces' edges
//                  (T-junctions), so the shell is several surfaces with boundaries in z = 0.
// With `portal`, a sky portal covers the opening (docs/DESIGN.md §2.9).
// Resting objects: a closed box on the floor and a bottomless cabinet against the x = 4 wall.
#include "metrolux/scene/builtin_scenes.h"
#include "metrolux/scene/shape_builder.h"

#include <algorithm>
#include <cmath>

namespace metrolux::builtin {

WindowOpening window_opening(float fraction) {
  constexpr float kW = 4.0f, kH = 2.8f;
  const float area = std::clamp(fraction, 1e-4f, 0.8f) * kW * kH;
  WindowOpening o;
  o.width = std::min(std::sqrt(area * 4.0f / 3.0f), kW - 0.2f);
  o.height = std::min(area / o.width, kH - 0.2f);
  o.x0 = 0.5f * (kW - o.width);
  o.y0 = std::min(0.9f, kH - 0.1f - o.height);
  return o;
}

Scene window_room(const WindowRoomOptions& options) {
  constexpr float kW = 4.0f, kH = 2.8f, kD = 5.0f;
  Scene scene;
  scene.materials = {
      {.name = "wall", .kd = Rgb{0.7f}},
      {.name = "floor", .kd = {0.45f, 0.38f, 0.3f}},
      {.name = "ceiling", .kd = Rgb{0.8f}},
      {.name = "box", .kd = {0.55f, 0.5f, 0.45f}},
  };
  enum : uint32_t { kWall, kFloor, kCeiling, kBox };
  shapes::MeshBuilder b(true);
  const Vec3 inside{kW / 2, kH / 2, kD / 2};
  auto quad = [&](Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t m) {
    b.quad(p0, p1, p2, p3, m, inside - (p0 + p1 + p2 + p3) * 0.25f);
  };
  quad({0, 0, 0}, {kW, 0, 0}, {kW, 0, kD}, {0, 0, kD}, kFloor);
  quad({0, kH, 0}, {kW, kH, 0}, {kW, kH, kD}, {0, kH, kD}, kCeiling);
  quad({0, 0, 0}, {0, kH, 0}, {0, kH, kD}, {0, 0, kD}, kWall);
  quad({kW, 0, 0}, {kW, kH, 0}, {kW, kH, kD}, {kW, 0, kD}, kWall);
  quad({0, 0, kD}, {kW, 0, kD}, {kW, kH, kD}, {0, kH, kD}, kWall);

  const WindowOpening o = window_opening(options.opening_fraction);
  const float x0 = o.x0, x1 = o.x0 + o.width, y0 = o.y0, y1 = o.y0 + o.height;
  if (options.t_junctions) {
    quad({0, 0, 0}, {x0, 0, 0}, {x0, kH, 0}, {0, kH, 0}, kWall);
    quad({x1, 0, 0}, {kW, 0, 0}, {kW, kH, 0}, {x1, kH, 0}, kWall);
    quad({x0, 0, 0}, {x1, 0, 0}, {x1, y0, 0}, {x0, y0, 0}, kWall);
    quad({x0, y1, 0}, {x1, y1, 0}, {x1, kH, 0}, {x0, kH, 0}, kWall);
  } else {
    const Vec3 outer[4] = {{0, 0, 0}, {kW, 0, 0}, {kW, kH, 0}, {0, kH, 0}};
    const Vec3 inner[4] = {{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}};
    uint32_t a[4], c[4];
    const Vec3 n{0, 0, 1};
    for (int k = 0; k < 4; ++k) {
      a[k] = b.vertex(outer[k], n);
      c[k] = b.vertex(inner[k], n);
    }
    // Counter-clockwise seen from +z (inside): winding normal +z, into the room.
    for (int k = 0; k < 4; ++k) {
      const int k1 = (k + 1) % 4;
      b.triangle(a[k], a[k1], c[k1], kWall);
      b.triangle(a[k], c[k1], c[k], kWall);
    }
  }

  if (options.resting_objects) {
    // A closed box on the floor (its bottom face lies on the floor).
    b.voxel_boundary(
        {1.0f, 1.8f}, {0.0f, 0.5f}, {2.8f, 3.4f}, [](int, int, int) { return true; }, 1, false,
        [](Vec3, Vec3) { return kBox; });
    // A cabinet without a bottom, its back against the x = 4 wall.
    b.voxel_boundary(
        {3.4f, kW}, {0.0f, 0.9f}, {3.6f, 4.6f}, [](int, int, int) { return true; }, 1, false,
        [](Vec3, Vec3 n) { return n.y < -0.5f ? shapes::kSkipFace : kBox; });
  }

  scene.mesh = b.take();
  scene.sky = Rgb{1.0f};
  if (options.portal)
    scene.portals.push_back(
        make_portal({Vec3{x0, y0, 0}, Vec3{x1, y0, 0}, Vec3{x1, y1, 0}, Vec3{x0, y1, 0}}, "window"));
  scene.camera.eye = {2.0f, 1.4f, 0.3f};
  scene.camera.target = {2.0f, 1.1f, 5.0f};
  scene.camera.up = {0, 1, 0};
  scene.camera.fov_y_deg = 60.0f;
  scene.camera.width = 384;
  scene.camera.height = 288;
  scene.has_camera = true;
  return scene;
}

Scene window_room() { return window_room(WindowRoomOptions{}); }

}  // namespace metrolux::builtin
