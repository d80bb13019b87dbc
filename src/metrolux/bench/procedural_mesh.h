#pragma once
// A procedural test and benchmark mesh (no files needed): a closed room [-1,1]^3 tessellated
// into a grid with inward-facing normals, random axis-aligned boxes (outward normals) and a UV
// sphere inside it. Every ray starting inside the room hits something.
#include "metrolux/geometry/mesh.h"

#include <cstdint>

namespace metrolux {

// Returns a mesh of roughly target_triangles triangles (within ~10% for targets >= 1000; at
// least 12 + 12 + 24), material id 0 everywhere, no shading normals. Deterministic in seed.
TriangleMesh make_procedural_mesh(size_t target_triangles, uint64_t seed);

// Appends an n x n grid over the parallelogram corner + [0,1] edge_u + [0,1] edge_v; its winding
// normal is along cross(edge_u, edge_v). 2 n^2 triangles.
void append_grid(TriangleMesh& mesh, Vec3 corner, Vec3 edge_u, Vec3 edge_v, int n);
// Appends the six faces of the box [lo, hi], each an n x n grid; normals outward if outward,
// else inward. 12 n^2 triangles.
void append_box(TriangleMesh& mesh, Vec3 lo, Vec3 hi, int n, bool outward);

}  // namespace metrolux
