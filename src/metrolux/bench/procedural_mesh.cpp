#include "metrolux/bench/procedural_mesh.h"

#include "metrolux/util/rng.h"

#include <cmath>

namespace metrolux {

void append_grid(TriangleMesh& mesh, Vec3 corner, Vec3 edge_u, Vec3 edge_v, int n) {
  auto base = static_cast<uint32_t>(mesh.positions.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      mesh.positions.push_back(corner + edge_u * (float(i) / float(n)) + edge_v * (float(j) / float(n)));
  auto id = [&](int i, int j) { return base + static_cast<uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      // Both triangles wind u then v, so their normal is along cross(edge_u, edge_v).
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      mesh.material_ids.push_back(0);
      mesh.material_ids.push_back(0);
    }
}

void append_box(TriangleMesh& mesh, Vec3 lo, Vec3 hi, int n, bool outward) {
  Vec3 ext = hi - lo;
  for (int axis = 0; axis < 3; ++axis) {
    int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;  // cross(e_a1, e_a2) = +e_axis
    Vec3 eu, ev;
    eu[a1] = ext[a1];
    ev[a2] = ext[a2];
    for (int side = 0; side < 2; ++side) {
      Vec3 corner = lo;
      if (side == 1) corner[axis] = hi[axis];
      // Outward normal is -e_axis on the lo side, +e_axis on the hi side.
      bool plus = (side == 1) == outward;
      if (plus)
        append_grid(mesh, corner, eu, ev, n);
      else
        append_grid(mesh, corner, ev, eu, n);
    }
  }
}

namespace {

void append_uv_sphere(TriangleMesh& mesh, Vec3 center, float radius, int stacks) {
  int slices = 2 * stacks;
  auto base = static_cast<uint32_t>(mesh.positions.size());
  for (int s = 0; s <= stacks; ++s) {
    float theta = kPi * float(s) / float(stacks);
    for (int k = 0; k <= slices; ++k) {
      float phi = 2.0f * kPi * float(k) / float(slices);
      mesh.positions.push_back(
          center + radius * Vec3{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)});
    }
  }
  auto id = [&](int s, int k) { return base + static_cast<uint32_t>(s * (slices + 1) + k); };
  for (int s = 0; s < stacks; ++s)
    for (int k = 0; k < slices; ++k) {
      // Outward winding; the degenerate triangles at the poles are skipped.
      if (s != 0) {
        mesh.triangles.push_back({id(s, k), id(s + 1, k), id(s, k + 1)});
        mesh.material_ids.push_back(0);
      }
      if (s != stacks - 1) {
        mesh.triangles.push_back({id(s, k + 1), id(s + 1, k), id(s + 1, k + 1)});
        mesh.material_ids.push_back(0);
      }
    }
}

}  // namespace

TriangleMesh make_procedural_mesh(size_t target_triangles, uint64_t seed) {
  TriangleMesh mesh;
  double target = static_cast<double>(target_triangles);
  // A quarter of the budget for the room, a quarter for the sphere, half for the boxes.
  int room_n = std::max(1, static_cast<int>(std::lround(std::sqrt(0.25 * target / 12.0))));
  append_box(mesh, {-1, -1, -1}, {1, 1, 1}, room_n, /*outward=*/false);
  int stacks = std::max(3, static_cast<int>(std::lround(std::sqrt(0.25 * target / 4.0))));
  append_uv_sphere(mesh, {0.3f, 0.2f, -0.1f}, 0.35f, stacks);
  Rng rng(seed, 7);
  long boxes = std::max(1L, std::lround(0.5 * target / 12.0));
  for (long b = 0; b < boxes; ++b) {
    Vec3 c{1.8f * rng.uniform() - 0.9f, 1.8f * rng.uniform() - 0.9f, 1.8f * rng.uniform() - 0.9f};
    Vec3 half{0.005f + 0.04f * rng.uniform(), 0.005f + 0.04f * rng.uniform(), 0.005f + 0.04f * rng.uniform()};
    append_box(mesh, c - half, c + half, 1, /*outward=*/true);  // inside [-0.95, 0.95]^3
  }
  return mesh;
}

}  // namespace metrolux
