#include "metrolux/geometry/smooth_vertices.h"

#include "metrolux/geometry/position_key.h"
#include "metrolux/util/disjoint_sets.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace metrolux {
namespace {}  // namespace

SmoothVertices build_smooth_vertices(const TriangleMesh& mesh, float crease_angle_deg) {
  const size_t nt = mesh.triangle_count();
  const size_t nv = mesh.vertex_count();
  // Weld bit-identical positions: canonical[v] = the first vertex with that position.
  const std::vector<uint32_t> canonical = weld_positions(mesh.positions);
  // Incidence lists: triangles (and corner) at each canonical vertex (CSR layout).
  std::vector<uint32_t> offset(nv + 1, 0);
  for (const auto& t : mesh.triangles)
    for (uint32_t v : t) ++offset[canonical[v] + 1];
  std::partial_sum(offset.begin(), offset.end(), offset.begin());
  std::vector<uint32_t> incident(offset[nv]);  // value: 3 * triangle + corner
  {
    std::vector<uint32_t> fill(offset.begin(), offset.end() - 1);
    for (uint32_t t = 0; t < nt; ++t)
      for (uint32_t c = 0; c < 3; ++c) incident[fill[canonical[mesh.triangles[t][c]]]++] = 3 * t + c;
  }
  std::vector<Vec3> normal(nt);
  for (size_t t = 0; t < nt; ++t) {
    Vec3 n = mesh.cross_normal(t);
    float len = length(n);
    normal[t] = len > 0 && std::isfinite(len) ? n / len : Vec3{};
  }
  const float cos_crease = std::cos(crease_angle_deg * kPi / 180.0f);
  auto material = [&](uint32_t t) { return mesh.material_ids.empty() ? 0u : mesh.material_ids[t]; };

  SmoothVertices out;
  out.corners.assign(nt, {0, 0, 0});
  DisjointSets sets;
  std::vector<uint32_t> root_vertex;
  for (uint32_t v = 0; v < nv; ++v) {
    const uint32_t begin = offset[v], end = offset[v + 1];
    if (begin == end) continue;
    const uint32_t n = end - begin;
    sets.reset(n);
    // Join pairs that share an edge at v and are alike (O(n^2) in the valence, which is small).
    for (uint32_t a = 0; a < n; ++a) {
      const uint32_t ta = incident[begin + a] / 3, ca = incident[begin + a] % 3;
      for (uint32_t b = a + 1; b < n; ++b) {
        const uint32_t tb = incident[begin + b] / 3, cb = incident[begin + b] % 3;
        if (ta == tb || material(ta) != material(tb)) continue;
        if (dot(normal[ta], normal[tb]) < cos_crease) continue;
        // Share an edge at v: one of ta's other two corners is one of tb's other two corners.
        bool shared = false;
        for (uint32_t i = 1; i < 3 && !shared; ++i)
          for (uint32_t j = 1; j < 3 && !shared; ++j)
            shared = canonical[mesh.triangles[ta][(ca + i) % 3]] == canonical[mesh.triangles[tb][(cb + j) % 3]];
        if (!shared) continue;
        sets.unite(a, b);
      }
    }
    root_vertex.assign(n, UINT32_MAX);
    for (uint32_t a = 0; a < n; ++a) {
      uint32_t r = sets.find(a);
      if (root_vertex[r] == UINT32_MAX) {
        root_vertex[r] = static_cast<uint32_t>(out.position_index.size());
        out.position_index.push_back(v);
      }
      out.corners[incident[begin + a] / 3][incident[begin + a] % 3] = root_vertex[r];
    }
  }
  return out;
}

}  // namespace metrolux
