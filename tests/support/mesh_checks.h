#pragma once
// Topology checks on triangle meshes for the geometry and scene tests. Edges are identified
// geometrically (bit-identical endpoint positions), so meshes whose faces carry separate vertex
// copies are judged by their shape, as the ray caster sees them.
#include "metrolux/geometry/mesh.h"

#include <bit>
#include <cstdint>
#include <map>
#include <tuple>
#include <vector>

namespace metrolux::test {

struct EdgeReport {
  size_t edges = 0;         // distinct geometric edges
  size_t boundary = 0;      // edges used by exactly one triangle
  size_t non_manifold = 0;  // edges used by three or more triangles
  size_t misoriented = 0;   // two-triangle edges traversed in the same direction by both
  std::vector<std::pair<Vec3, Vec3>> boundary_edges;
  bool watertight() const { return boundary == 0 && non_manifold == 0; }
  bool consistently_oriented() const { return misoriented == 0; }
};

inline EdgeReport edge_report(const TriangleMesh& mesh) {
  using P = std::tuple<uint32_t, uint32_t, uint32_t>;
  auto key = [](Vec3 p) {
    return P{std::bit_cast<uint32_t>(p.x + 0.0f), std::bit_cast<uint32_t>(p.y + 0.0f),
             std::bit_cast<uint32_t>(p.z + 0.0f)};
  };
  struct Use {
    int forward = 0, backward = 0;
    Vec3 a, b;
  };
  std::map<std::pair<P, P>, Use> uses;
  for (size_t t = 0; t < mesh.triangle_count(); ++t)
    for (int i = 0; i < 3; ++i) {
      Vec3 a = mesh.vertex(t, i), b = mesh.vertex(t, (i + 1) % 3);
      P ka = key(a), kb = key(b);
      bool forward = ka < kb;
      auto& u = uses[forward ? std::pair{ka, kb} : std::pair{kb, ka}];
      (forward ? u.forward : u.backward)++;
      u.a = a;
      u.b = b;
    }
  EdgeReport r;
  r.edges = uses.size();
  for (const auto& [k, u] : uses) {
    int n = u.forward + u.backward;
    if (n == 1) {
      ++r.boundary;
      r.boundary_edges.push_back({u.a, u.b});
    } else if (n > 2) {
      ++r.non_manifold;
    } else if (u.forward != 1) {
      ++r.misoriented;
    }
  }
  return r;
}

// True if the triangle is numerically degenerate by clean_mesh's criterion (doubled area at most
// 1e-12 of the squared longest edge) or has repeated or coincident corners.
inline bool is_degenerate(const TriangleMesh& mesh, size_t t) {
  Vec3 p0 = mesh.vertex(t, 0), p1 = mesh.vertex(t, 1), p2 = mesh.vertex(t, 2);
  Vec3 e0 = p1 - p0, e1 = p2 - p0, e2 = p2 - p1;
  float longest2 = std::max({dot(e0, e0), dot(e1, e1), dot(e2, e2)});
  float area2 = length(cross(e0, e1));
  return !(area2 > 1e-12f * longest2) || p0 == p1 || p1 == p2 || p0 == p2;
}

}  // namespace metrolux::test
