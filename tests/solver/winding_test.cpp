// Tessellation keeps every patch's winding. On non-convex closed enclosures (the
// built-in L shape, and a stepped enclosure with a reentrant corner on two axes), as built and
// with separate vertex copies per triangle, at several patch counts and by both tessellation
// limits: every child triangle's geometric normal is its parent's (the input triangle that
// contains it), and in the uniform furnace every patch's front side (the emitting side, facing
// the inside) carries Le / (1 - rho) while its back side (facing the outside) stays dark. A
// patch with flipped winding fails both: its front gets Le only, its back the reflected part.
#include "metrolux/geometry/tessellate.h"
#include "metrolux/scene/load.h"
#include "metrolux/scene/shape_builder.h"
#include "solver_test_util.h"

#include <gtest/gtest.h>

namespace metrolux::test {
namespace {

// The input triangle whose plane and interior contain p, or SIZE_MAX.
size_t containing_triangle(const TriangleMesh& m, Vec3 p) {
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    Vec3 a = m.vertex(t, 0), b = m.vertex(t, 1), c = m.vertex(t, 2);
    Vec3 n = cross(b - a, c - a);
    float n2 = dot(n, n);
    if (!(n2 > 0) || std::abs(dot(p - a, n)) > 1e-4f * std::sqrt(n2)) continue;
    float u = dot(cross(c - b, p - b), n) / n2, v = dot(cross(a - c, p - c), n) / n2;
    if (u >= -1e-5f && v >= -1e-5f && 1 - u - v >= -1e-5f) return t;
  }
  return SIZE_MAX;
}

// Every triangle with its own three vertex copies (as OBJ faces with per-face corners load).
TriangleMesh unwelded(const TriangleMesh& in) {
  TriangleMesh m;
  for (size_t t = 0; t < in.triangle_count(); ++t) {
    auto b = static_cast<uint32_t>(m.positions.size());
    for (int i = 0; i < 3; ++i) m.positions.push_back(in.vertex(t, i));
    m.triangles.push_back({b, b + 1, b + 2});
    m.material_ids.push_back(in.material_ids[t]);
  }
  return m;
}

// A closed inward enclosure of 3 x 2 x 2 cells with a column and a step taken out: reentrant
// edges along all three axes.
Scene stepped_enclosure() {
  Scene scene;
  scene.materials = {{.name = "wall", .kd = Rgb{0.5f}, .Le = Rgb{1.0f}}};
  shapes::MeshBuilder b(false);
  b.voxel_boundary(
      {0, 1, 2, 3}, {0, 1, 2}, {0, 1, 3},
      [](int i, int j, int k) { return !(i == 1 && k == 1) && !(j == 1 && i == 2); }, 3, true,
      [](Vec3, Vec3) { return 0u; });
  scene.mesh = b.take();
  return scene;
}

std::vector<std::pair<std::string, Scene>> enclosures() {
  std::vector<std::pair<std::string, Scene>> out;
  out.emplace_back("furnace_lshape", load_scene("furnace_lshape"));
  Scene copies = load_scene("furnace_lshape");
  copies.mesh = unwelded(copies.mesh);
  out.emplace_back("furnace_lshape_unwelded", std::move(copies));
  out.emplace_back("stepped", stepped_enclosure());
  return out;
}

TEST(Winding, EveryChildKeepsItsParentsNormal) {
  for (const auto& [name, scene] : enclosures()) {
    const TriangleMesh& input = scene.mesh;
    for (long long patches : {700, 2500, 4000, 6100}) {
      for (bool by_area : {false, true}) {
        TriangleMesh m = input;
        TessellationOptions opt;
        if (by_area)
          opt.max_area = total_area(input) / double(patches);
        else
          opt.target_patches = patches;
        tessellate(m, opt);
        size_t flipped = 0, orphans = 0;
        for (size_t t = 0; t < m.triangle_count(); ++t) {
          size_t parent = containing_triangle(input, m.centroid(t));
          if (parent == SIZE_MAX) {
            ++orphans;
            continue;
          }
          flipped += dot(normalize(m.cross_normal(t)), normalize(input.cross_normal(parent))) < 0.999f;
        }
        EXPECT_EQ(flipped, 0u) << name << ", " << patches << (by_area ? " by area" : " by count");
        EXPECT_EQ(orphans, 0u) << name << ", " << patches << (by_area ? " by area" : " by count");
      }
    }
  }
}

TEST(Winding, FurnaceValueOnTheFrontOfEveryPatch) {
  constexpr float kLe = 1.0f, kRho = 0.5f;
  const double expected = kLe / (1.0 - kRho);
  for (auto& [name, scene] : enclosures()) {
    for (long long patches : {1500, 4000}) {
      WorldOptions wo;
      wo.tessellation.target_patches = patches;
      World world(uniform_furnace(scene, kLe, kRho), wo);
      SolverOptions o;
      o.method = SolverMethod::shooting;
      o.rays = 400 * static_cast<long long>(world.patch_count());
      o.threads = 2;
      o.seed = 7;
      const std::vector<double> v = side_luminance(solve(world, o));
      // A flipped patch has front = Le = expected / 2 and back = rho * expected; with 400 rays per
      // patch the measured per-patch spread is below 10% of the furnace value.
      size_t bad_front = 0, bad_back = 0;
      for (size_t p = 0; p < world.patch_count(); ++p) {
        bad_front += std::abs(v[2 * p] - expected) > 0.3 * expected;
        bad_back += v[2 * p + 1] > 0.05 * expected;
      }
      EXPECT_EQ(bad_front, 0u) << name << " at " << patches << " patches";
      EXPECT_EQ(bad_back, 0u) << name << " at " << patches << " patches";
    }
  }
}

}  // namespace
}  // namespace metrolux::test
