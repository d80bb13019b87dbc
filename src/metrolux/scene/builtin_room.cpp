// The "room" built-in: the paper's test case (§3: "a room with columns and a Beethoven,
// tessellated to 22767 patches and illuminated by an area light source in the non-visible
// corner of the room"), generated in code. A torus knot stands in for the Beethoven bust: like
// it, a curved object of many small, high-albedo patches far from the light.
//
// Metres, y up. Room [0,10] x [0,3] x [0,8], 1 m wall cells, closed (every wall edge is shared
// by two wall triangles). Light: the 2 x 1 m ceiling cells x in [0,2], z in [0,1], facing down,
// behind the camera (which stands at z = 2.2 looking along +z) so it is never seen directly nor
// in the glossy floor.
#include "metrolux/scene/builtin_scenes.h"
#include "metrolux/scene/shape_builder.h"

#include <numeric>

namespace metrolux::builtin {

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
  b.voxel_boundary(range(10), range(3), range(8), [](int, int, int) { return true; }, 1, true,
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
  b.voxel_boundary({4.6f, 5.4f}, {0.0f, ped_top}, {4.6f, 5.4f}, [](int, int, int) { return true; }, 4, false,
                   [](Vec3, Vec3 n) { return n.y < -0.5f ? shapes::kSkipFace : kPedestal; });

  // The statue: a (2,3) torus knot, 320 x 32 quads = 20480 patches of ~1.6 x 1.6 cm, standing
  // on the pedestal (its lowest point 1 cm into the pedestal top).
  shapes::MeshBuilder knot(true);
  const Vec3 knot_origin{5.0f, 0.0f, 5.0f};
  float lowest = knot.torus_knot(knot_origin, 0.2f, 0.08f, 2, 3, 320, 32, kStatue);
  TriangleMesh knot_mesh = knot.take();
  const float lift = ped_top - 0.01f - lowest;
  for (auto& p : knot_mesh.positions) p.y += lift;
  b.mesh().append(knot_mesh, 0);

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
