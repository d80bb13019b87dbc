#pragma once
// Smooth vertices of a triangle mesh: a mesh vertex is split into several "smooth vertices"
// where the triangles around it differ in material or meet at a sharp crease, so that anything
// interpolated over them (radiance: render/vertex_radiance.h; shading normals: world/world.h)
// never bleeds across a material boundary or an edge of a box.
//
// Rules, per mesh vertex (positions that are bit-identical count as one vertex, so meshes that
// duplicate vertices per face still smooth across coplanar faces):
//   two patches around the vertex belong to the same smooth vertex iff they are connected by a
//   chain of patches around it in which consecutive patches share an edge at the vertex, have the
//   same material, and have geometric normals within `crease_angle_deg` of each other
//   (so flipped winding, 180 degrees, always splits).
#include "metrolux/geometry/mesh.h"

#include <array>
#include <cstdint>
#include <vector>

namespace metrolux {

inline constexpr float kDefaultCreaseAngleDeg = 30.0f;

struct SmoothVertices {
  // Per triangle, the smooth vertex of each corner.
  std::vector<std::array<uint32_t, 3>> corners;
  // Per smooth vertex, the mesh vertex (index into positions) it sits on.
  std::vector<uint32_t> position_index;
  size_t vertex_count() const { return position_index.size(); }
};

// Splits the mesh vertices as described above. material_ids may be empty (all one material).
SmoothVertices build_smooth_vertices(const TriangleMesh& mesh, float crease_angle_deg = kDefaultCreaseAngleDeg);

}  // namespace metrolux
