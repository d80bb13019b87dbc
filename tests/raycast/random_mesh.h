#pragma once
// Test meshes and rays for the raycast tests.
#include "metrolux/geometry/mesh.h"
#include "metrolux/bench/procedural_mesh.h"
#include "metrolux/raycast/raycaster.h"
#include "metrolux/util/rng.h"

#include <cmath>

namespace metrolux::test {

inline Vec3 uniform_sphere(Rng& rng) {
  float z = 1.0f - 2.0f * rng.uniform();
  float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
  float phi = 2.0f * kPi * rng.uniform();
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// `random_triangles` random triangles (edges ~0.1..0.5, random orientation, some intersecting
// each other) inside a closed room [-1,1]^3 tessellated 4x4 per face (inward normals),
// everything multiplied by `scale` and shifted by `offset`.
inline TriangleMesh random_mesh(int random_triangles, uint64_t seed, float scale = 1.0f, Vec3 offset = {}) {
  TriangleMesh mesh;
  append_box(mesh, {-1, -1, -1}, {1, 1, 1}, 4, /*outward=*/false);
  Rng rng(seed, 1);
  for (int i = 0; i < random_triangles; ++i) {
    Vec3 c{1.6f * rng.uniform() - 0.8f, 1.6f * rng.uniform() - 0.8f, 1.6f * rng.uniform() - 0.8f};
    float size = 0.05f + 0.2f * rng.uniform();
    auto base = static_cast<uint32_t>(mesh.positions.size());
    for (int k = 0; k < 3; ++k) mesh.positions.push_back(c + uniform_sphere(rng) * size);
    mesh.triangles.push_back({base, base + 1, base + 2});
    mesh.material_ids.push_back(0);
  }
  for (auto& p : mesh.positions) p = p * scale + offset;
  return mesh;
}

}  // namespace metrolux::test
