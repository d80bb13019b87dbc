// The "room" built-in: the paper's test case (§3: "a room with columns and a Beethoven,
// tessellated to 22767 patches and illuminated by an area light source in the non-visible
// corner of the room"), generated in code. A bumpy upright blob stands in for the Beethoven
// bust: like it, a compact curved object of many small, high-albedo patches far from the light.
//
// Metres, y up. Room [0,10] x [0,3] x [0,8], 1 m wall cells, closed (every wall edge is shared
// by two wall triangles). Light: the 2 x 1 m ceiling cells x in [0,2], z in [0,1], facing down,
// behind the camera (which stands at z = 2.2 looking along +z) so it is never seen directly nor
// in the glossy floor.
#include "metrolux/scene/builtin_scenes.h"
#include "metrolux/scene/shape_builder.h"

#include <cmath>
#include <numeric>

namespace metrolux::builtin {
namespace {

// Icosphere (level 5) of radius 0.28 m around (5, ., 5), radius modulated by
// 1 + 0.06 sin(7x) sin(5y) cos(6z) on the unit sphere, stretched 1.3x in y, its lowest point at
// y = bottom. Shading normals are the area-weighted face normals of the deformed surface.
TriangleMesh statue_mesh(float bottom, uint32_t material) {
  constexpr float kRadius = 0.28f, kStretch = 1.3f;
  shapes::MeshBuilder sphere(false);
  sphere.icosphere(Vec3{0, 0, 0}, 1.0f, 5, false, [&](Vec3) { return material; });
  TriangleMesh m = sphere.take();
  float lowest = INFINITY;
  for (Vec3& p : m.positions) {
    Vec3 u = normalize(p);
    float r = kRadius * (1.0f + 0.06f * std::sin(7 * u.x) * std::sin(5 * u.y) * std::cos(6 * u.z));
    p = Vec3{u.x * r, u.y * r * kStretch, u.z * r};
    lowest = std::min(lowest, p.y);
  }
  for (Vec3& p : m.positions) p = p + Vec3{5.0f, bottom - lowest, 5.0f};
  m.normals.assign(m.positions.size(), Vec3{});
  for (size_t t = 0; t < m.triangle_count(); ++t)
    for (uint32_t v : m.triangles[t]) m.normals[v] += m.cross_normal(t);
  for (Vec3& n : m.normals) n = normalize(n);
  return m;
}

}  // namespace

Scene room() {
  Scene scene;
  scene.materials = {
      {.name = "wall", .kd = {0.7f, 0.7f, 0.68f}},
      {.name = "floor", .kd = {0.4f, 0.34f, 0.28f}, .ks = Rgb{0.3f}, .exponent = 20.0f},
      {.name = "ceiling", .kd = Rgb{0.75f}},
      {.name = "back_wall", .kd = {0.45f, 0.52f, 0.65f}},
      {.name = "light", .kd = Rgb{0.75f}, .Le = {12.0f, 11.0f, 9.5f}},
      {.name = "column", .kd = {0.6f, 0.58f, 0.55f}},
      {.name = "pedestal", .kd = Rgb{0.5f}},
      {.name = "statue", .kd = Rgb{0.8f}},
  };
  enum : uint32_t { kWall, kFloor, kCeiling, kBackWall, kLight, kColumn, kPedestal, kStatue };
  shapes::MeshBuilder b(true);

  auto range = [](int n) {
    std::vector<float> v(static_cast<size_t>(n) + 1);
    std::iota(v.begin(), v.end(), 0.0f);
    return v;
  };
  b.voxel_boundary(
      range(10), range(3), range(8), [](int, int, int) { return true; }, 1, true,
      [](Vec3 c, Vec3 n) -> uint32_t {
        if (n.y > 0.5f) return kFloor;
        if (n.y < -0.5f) return (c.x < 2 && c.z < 1) ? kLight : kCeiling;
        if (n.z < -0.5f) return kBackWall;  // the wall at z = 8, facing the camera
        return kWall;
      });

  // Four floor-to-ceiling columns (open tubes: their ends are covered by floor and ceiling).
  for (auto [cx, cz] : {std::pair{2.0f, 3.5f}, {8.0f, 3.5f}, {2.5f, 7.0f}, {7.5f, 7.0f}})
    b.cylinder(cx, cz, 0.25f, 0.0f, 3.0f, 24, 6, kColumn);

  // Pedestal: a 0.8 x 0.9 x 0.8 m block on the floor (no bottom face), faces 4 x 4 cells.
  const float ped_top = 0.9f;
  b.voxel_boundary(
      {4.6f, 5.4f}, {0.0f, ped_top}, {4.6f, 5.4f}, [](int, int, int) { return true; }, 4, false,
      [](Vec3, Vec3 n) { return n.y < -0.5f ? shapes::kSkipFace : kPedestal; });

  // The statue: a bust-like closed blob — an icosphere of 20480 patches (~1.1 x 1.1 cm),
  // stretched upright and modulated by smooth bumps, standing on the pedestal (its lowest point
  // 1 cm into the pedestal top). Compact like the paper's Beethoven: a thin tube (an earlier
  // torus knot) is left by almost every small Metropolis step, which then loses its advantage.
  b.mesh().append(statue_mesh(ped_top - 0.01f, kStatue), 0);

  scene.mesh = b.take();
  scene.camera.eye = {5.0f, 1.45f, 2.2f};
  scene.camera.target = {5.0f, 1.35f, 5.0f};
  scene.camera.up = {0, 1, 0};
  scene.camera.fov_y_deg = 45.0f;
  scene.camera.width = 800;
  scene.camera.height = 600;
  scene.has_camera = true;
  return scene;
}

}  // namespace metrolux::builtin
