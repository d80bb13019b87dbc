// No light through thin two-sided walls (docs/DESIGN.md §2.1): two closed rooms share one wall made
// of a single two-sided patch; the light is in the left room. The right room, and the right
// side of the shared wall, must stay exactly black while the left side of the wall is lit.
#include "solver_test_util.h"

#include <gtest/gtest.h>

namespace metrolux::test {
namespace {

// Adds the quad p0 p1 p2 p3 (clockwise seen from the side its normal faces).
void add_quad(TriangleMesh& m, Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t mat) {
  auto base = static_cast<uint32_t>(m.positions.size());
  for (Vec3 p : {p0, p1, p2, p3}) m.positions.push_back(p);
  // Wound so that the normal (p1-p0)x(p2-p0) of each triangle faces the side named below.
  m.triangles.push_back({base, base + 2, base + 1});
  m.triangles.push_back({base, base + 3, base + 2});
  m.material_ids.push_back(mat);
  m.material_ids.push_back(mat);
}

// Inward-facing box faces of [x0,x1]x[0,1]x[0,1] except the face at x = skip_x.
void add_room(TriangleMesh& m, float x0, float x1, float skip_x, uint32_t mat) {
  add_quad(m, {x0, 0, 0}, {x1, 0, 0}, {x1, 0, 1}, {x0, 0, 1}, mat);                    // floor, normal +y
  add_quad(m, {x0, 1, 0}, {x0, 1, 1}, {x1, 1, 1}, {x1, 1, 0}, mat);                    // ceiling, -y
  add_quad(m, {x0, 0, 0}, {x0, 1, 0}, {x1, 1, 0}, {x1, 0, 0}, mat);                    // z = 0, +z
  add_quad(m, {x0, 0, 1}, {x1, 0, 1}, {x1, 1, 1}, {x0, 1, 1}, mat);                    // z = 1, -z
  if (skip_x != x0) add_quad(m, {x0, 0, 0}, {x0, 0, 1}, {x0, 1, 1}, {x0, 1, 0}, mat);  // +x
  if (skip_x != x1) add_quad(m, {x1, 0, 0}, {x1, 1, 0}, {x1, 1, 1}, {x1, 0, 1}, mat);  // -x
}

TEST(ThinWall, LightDoesNotLeakThroughATwoSidedPatch) {
  Scene scene;
  scene.name = "two rooms";
  Material wall{"wall", Rgb{0.7f}, Rgb{0}, 1, Rgb{0}, false};
  Material light{"light", Rgb{0.0f}, Rgb{0}, 1, Rgb{5}, false};
  scene.materials = {wall, light};
  TriangleMesh& m = scene.mesh;
  add_room(m, 0, 1, 1, 0);
  add_room(m, 1, 2, 1, 0);
  add_quad(m, {1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}, 0);  // the shared wall, one two-sided patch pair
  add_quad(m, {0.4f, 0.99f, 0.4f}, {0.4f, 0.99f, 0.6f}, {0.6f, 0.99f, 0.6f}, {0.6f, 0.99f, 0.4f}, 1);  // faces -y
  World world(std::move(scene));  // patches are Morton-reordered: find them by geometry
  SolverOptions o;
  o.rays = 200000;
  o.threads = 2;
  for (SolverMethod method : {SolverMethod::metropolis, SolverMethod::shooting}) {
    o.method = method;
    RadianceState st = solve(world, o);
    int lit_left = 0, checked_right = 0;
    for (size_t p = 0; p < world.patch_count(); ++p) {
      const PatchGeometry& g = world.patch(p);
      Vec3 c = g.p0 + (g.e1 + g.e2) / 3.0f;
      for (bool front : {true, false}) {
        size_t s = side_index(p, front);
        Vec3 n = st.side_normal(s);
        bool on_shared_wall = std::abs(c.x - 1.0f) < 1e-6f && std::abs(g.normal.x) > 0.99f;
        bool faces_right = on_shared_wall ? n.x > 0 : c.x > 1.0f;
        if (on_shared_wall && !faces_right && luminance(st.side(s).Ld) > 0) ++lit_left;
        if (faces_right) {
          ++checked_right;
          EXPECT_EQ(luminance(st.side(s).Ld), 0.0f) << "light leaked to patch " << p << " side " << front;
        }
      }
    }
    EXPECT_EQ(lit_left, 2) << "both triangles of the shared wall are lit on the left side";
    EXPECT_GT(checked_right, 20);
  }
}

}  // namespace
}  // namespace metrolux::test
