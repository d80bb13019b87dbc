// Light through a window pane in the solver (solver/thin_sheets.h, docs/DESIGN.md §2.4): two
// closed rooms share a wall; the light is in the left room. With the shared wall a thin glass
// sheet, the right room receives the light that reaches it with the wall open, less the sheet's
// Fresnel loss (1 - 2R/(1+R): 7.7% at normal incidence, more toward grazing), by plain shooting
// and by Metropolis alike (the receiver-first connections and gathering rays cross the sheet on
// the same straight line as the shooting rays, so the estimators agree).
#include "solver_test_util.h"

#include <gtest/gtest.h>

namespace metrolux::test {
namespace {

void add_quad(TriangleMesh& m, Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3, uint32_t mat) {
  auto base = static_cast<uint32_t>(m.positions.size());
  for (Vec3 p : {p0, p1, p2, p3}) m.positions.push_back(p);
  m.triangles.push_back({base, base + 2, base + 1});
  m.triangles.push_back({base, base + 3, base + 2});
  m.material_ids.push_back(mat);
  m.material_ids.push_back(mat);
}

// Inward box faces of [x0,x1]x[0,1]x[0,1] without its x faces, each face split in 4x4 quads.
void add_room(TriangleMesh& m, float x0, float x1, uint32_t mat) {
  const int n = 4;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float a0 = x0 + (x1 - x0) * i / n, a1 = x0 + (x1 - x0) * (i + 1) / n;
      const float b0 = float(j) / n, b1 = float(j + 1) / n;
      add_quad(m, {a0, 0, b0}, {a1, 0, b0}, {a1, 0, b1}, {a0, 0, b1}, mat);  // floor, +y
      add_quad(m, {a0, 1, b0}, {a0, 1, b1}, {a1, 1, b1}, {a1, 1, b0}, mat);  // ceiling, -y
      add_quad(m, {a0, b0, 0}, {a0, b1, 0}, {a1, b1, 0}, {a1, b0, 0}, mat);  // z = 0, +z
      add_quad(m, {a0, b0, 1}, {a1, b0, 1}, {a1, b1, 1}, {a0, b1, 1}, mat);  // z = 1, -z
    }
}

enum class Wall { open, sheet, opaque };

// The power the right room's floor reflects (sum of Lum(Ld) * area over its sides facing up).
double right_floor_power(Wall wall, SolverMethod method) {
  Scene scene;
  scene.name = "two rooms";
  Material grey{"grey", Rgb{0.6f}, Rgb{0}, 1, Rgb{0}, false};
  Material light{"light", Rgb{0.0f}, Rgb{0}, 1, Rgb{5}, false};
  Material glass{"glass", Rgb{0.0f}, Rgb{0.2f}, 1e4f, Rgb{0}, false};
  glass.bsdf.type = BsdfType::thin_dielectric;
  scene.materials = {grey, light, glass};
  TriangleMesh& m = scene.mesh;
  add_room(m, 0, 1, 0);
  add_room(m, 1, 2, 0);
  add_quad(m, {0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}, 0);  // x = 0, +x
  add_quad(m, {2, 0, 0}, {2, 1, 0}, {2, 1, 1}, {2, 0, 1}, 0);  // x = 2, -x
  if (wall != Wall::open) add_quad(m, {1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}, wall == Wall::sheet ? 2u : 0u);
  add_quad(m, {0.4f, 0.99f, 0.4f}, {0.4f, 0.99f, 0.6f}, {0.6f, 0.99f, 0.6f}, {0.6f, 0.99f, 0.4f}, 1);
  World world(std::move(scene));
  SolverOptions o;
  o.rays = 300000;
  o.threads = 2;
  o.method = method;
  const RadianceState st = solve(world, o);
  double power = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) {
    const PatchGeometry& g = world.patch(p);
    const Vec3 c = g.p0 + (g.e1 + g.e2) / 3.0f;
    if (c.x < 1.0f || c.y > 1e-3f) continue;
    for (bool front : {true, false}) {
      const size_t s = side_index(p, front);
      if (st.side_normal(s).y > 0.5f) power += luminance(st.side(s).Ld) * world.patch_area(p);
    }
  }
  return power;
}

TEST(ThinSheets, LightPassesAWindowPaneWithItsFresnelLoss) {
  for (SolverMethod method : {SolverMethod::shooting, SolverMethod::metropolis}) {
    const double open = right_floor_power(Wall::open, method);
    const double sheet = right_floor_power(Wall::sheet, method);
    const double opaque = right_floor_power(Wall::opaque, method);
    SCOPED_TRACE(method == SolverMethod::shooting ? "shooting" : "metropolis");
    EXPECT_GT(open, 0.0);
    EXPECT_EQ(opaque, 0.0);
    // Light crosses the pane at all angles (mean loss above the normal-incidence 7.7%), and
    // the right room's light returning through the open wall is cut too: 0.75..0.93.
    EXPECT_GT(sheet / open, 0.75);
    EXPECT_LT(sheet / open, 0.93);
  }
}

}  // namespace
}  // namespace metrolux::test
