#pragma once
// The one triangle mesh of a scene: all objects merged, world space. After tessellation every
// triangle is a patch of the finite-element solution, and the triangle index is the patch id
// that the ray caster returns.
#include "metrolux/math/vec.h"

#include <array>
#include <cstdint>
#include <vector>

namespace metrolux {

struct TriangleMesh {
  std::vector<Vec3> positions;
  // Optional per-vertex shading normals: empty, or one per position; a zero (or otherwise
  // invalid) normal means "unknown" and is replaced by a smooth one (world/world.h).
  std::vector<Vec3> normals;
  // Optional per-vertex texture coordinates: empty, or one per position (math/vec.h Vec2 for the
  // convention). Clean-up, tessellation (midpoints) and append carry them.
  std::vector<Vec2> uvs;
  std::vector<std::array<uint32_t, 3>> triangles;
  // Index into Scene::materials, one per triangle.
  std::vector<uint32_t> material_ids;

  size_t triangle_count() const { return triangles.size(); }
  size_t vertex_count() const { return positions.size(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_uvs() const { return !uvs.empty(); }

  Vec3 vertex(size_t tri, int corner) const { return positions[triangles[tri][corner]]; }
  // Unnormalised geometric normal (p1-p0)x(p2-p0): its length is twice the area.
  Vec3 cross_normal(size_t tri) const {
    return cross(vertex(tri, 1) - vertex(tri, 0), vertex(tri, 2) - vertex(tri, 0));
  }
  float area(size_t tri) const { return 0.5f * length(cross_normal(tri)); }
  Vec3 centroid(size_t tri) const { return (vertex(tri, 0) + vertex(tri, 1) + vertex(tri, 2)) / 3.0f; }

  // Bytes of the five arrays (capacity).
  size_t memory_bytes() const;

  // Appends another mesh; its material ids are offset by material_offset. If either mesh has
  // shading normals, the result has them, with zero ("unknown") normals for the other's vertices;
  // the same for texture coordinates (0, 0 for the vertices of a part without them).
  void append(const TriangleMesh& other, uint32_t material_offset);
};

struct Bounds {
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  void extend(Vec3 p) {
    lo = min(lo, p);
    hi = max(hi, p);
  }
  bool empty() const { return lo.x > hi.x; }
  Vec3 extent() const { return empty() ? Vec3{} : hi - lo; }
  Vec3 center() const { return (lo + hi) * 0.5f; }
  float diagonal() const { return length(extent()); }
};

// Bounds over the vertices referenced by triangles (unreferenced vertices do not count).
Bounds bounds_of(const TriangleMesh& mesh);
// Sum of triangle areas (double accumulation).
double total_area(const TriangleMesh& mesh);

}  // namespace metrolux
