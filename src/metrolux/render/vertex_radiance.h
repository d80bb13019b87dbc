#pragma once
// Smooth per-vertex radiance over the patch mesh (ALGORITHM.md §6 "Indirect, diffuse part"): the
// value at a vertex is the area-weighted average of the values of the patches around it, but a
// vertex is split into several "smooth vertices" where the patches around it differ in material
// or meet at a sharp crease, so that colour never bleeds across a material boundary or an edge
// of a box. Shared by the patch preview (render/patch_view.h) and the bake (io/bake.h).
//
// Rules, per mesh vertex (positions that are bit-identical count as one vertex, so meshes that
// duplicate vertices per face still smooth across coplanar faces):
//   two patches around the vertex belong to the same smooth vertex iff they are connected by a
//   chain of patches around it in which consecutive patches share an edge at the vertex, have the
//   same material, and have geometric normals within `crease_angle_deg` of each other
//   (so flipped winding, 180 degrees, always splits).
#include "metrolux/geometry/mesh.h"
#include "metrolux/math/vec.h"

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
SmoothVertices build_smooth_vertices(const TriangleMesh& mesh,
                                     float crease_angle_deg = kDefaultCreaseAngleDeg);

// Per smooth vertex: sum over the triangles at it of area * value / sum of their areas
// (zero-area triangles get weight 0 unless all are, then the plain mean). per_triangle has one
// value per triangle.
std::vector<Rgb> average_to_vertices(const TriangleMesh& mesh, const SmoothVertices& smooth,
                                     const std::vector<Rgb>& per_triangle);
// The same with per-triangle weights instead of the areas (weights empty: the areas). With the
// open areas at contacts (World::open_area_of) a side buried under an object, whose radiance is
// 0, does not pull the vertices it shares with open sides down.
std::vector<Rgb> average_to_vertices(const TriangleMesh& mesh, const SmoothVertices& smooth,
                                     const std::vector<Rgb>& per_triangle, const std::vector<float>& weights);

// Smooth radiance of both sides of every patch.
struct VertexRadiance {
  SmoothVertices smooth;
  std::vector<Rgb> front, back;  // per smooth vertex: average of the adjacent patches' side values

  // Barycentric interpolation at (b1, b2) of `patch` on side `front_side`.
  Rgb at(size_t patch, bool front_side, float b1, float b2) const {
    const auto& c = smooth.corners[patch];
    const std::vector<Rgb>& v = front_side ? front : back;
    return v[c[0]] * (1 - b1 - b2) + v[c[1]] * b1 + v[c[2]] * b2;
  }
};

// front_values / back_values: one value per triangle (the side's radiance); front_weights /
// back_weights: per-triangle averaging weights of each side (empty: the areas).
VertexRadiance make_vertex_radiance(const TriangleMesh& mesh, const std::vector<Rgb>& front_values,
                                    const std::vector<Rgb>& back_values,
                                    float crease_angle_deg = kDefaultCreaseAngleDeg,
                                    const std::vector<float>& front_weights = {},
                                    const std::vector<float>& back_weights = {});

}  // namespace metrolux
