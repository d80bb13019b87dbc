#pragma once
// Mesh clean-up and tessellation into patches (docs/DESIGN.md §2.1).
#include "metrolux/geometry/mesh.h"
#include "metrolux/util/bound.h"

#include <string>
#include <vector>

namespace metrolux {

struct CleanStats {
  size_t dropped_nonfinite = 0;   // triangles with a NaN/inf vertex or an out-of-range index
  size_t dropped_degenerate = 0;  // zero-area (or numerically zero) triangles, repeated indices
  size_t dropped() const { return dropped_nonfinite + dropped_degenerate; }
};

// Drops non-finite and degenerate triangles in place and removes vertices no triangle uses.
// Logs one warning naming `where` with the counts if anything was dropped. Throws
// metrolux::Error naming `where` if no valid triangle remains (or the mesh was empty).
CleanStats clean_mesh(TriangleMesh& mesh, const std::string& where);

// Drops, in place, every triangle that repeats an earlier one: the same three positions
// (bit-exact, in any order) and the same material (clean.cpp says why). Returns how many.
// Vertices are left as they are.
size_t drop_duplicate_triangles(TriangleMesh& mesh);

struct TessellationOptions {
  // The most patches any command tessellates to: far beyond what the solver is for, and about
  // 7 GB of solver state; larger requests are absurd options, refused before any work.
  static constexpr long long kMaxPatches = 10'000'000;
  static constexpr Bound<long long> kPatchesRange{0, kMaxPatches};  // 0: no subdivision

  double max_area = 0;                      // > 0: split until every patch is at most this area
  long long target_patches = 0;             // > 0: choose max_area so the patch count is within a few %
  bool morton_order = true;                 // reorder patches along a Morton curve of their centroids
  std::vector<uint32_t> unsplit_materials;  // triangles of these material ids are never split
};

struct TessellationStats {
  size_t input_triangles = 0, patches = 0;
  double max_area_used = 0;
  double seconds = 0;  // wall time of tessellate() (bisection and Morton reordering)
};

// Splits triangles (longest-edge bisection, sharing vertices so neighbours stay conforming where
// they shared an edge) until the options are met; patch areas sum to the input area. With
// neither limit set, only reorders (if morton_order). Material ids and shading normals follow.
TessellationStats tessellate(TriangleMesh& mesh, const TessellationOptions& options);

// Adaptive refinement (docs/DESIGN.md §2.1, automatic patches): splits each triangle listed in `marked` (indices into
// the mesh as it is) by conforming longest-edge bisection until every piece of it is at most area_fraction of its area
// (0.25: about four pieces). The LEPP neighbours split on the way are split only once; triangles of unsplit_materials
// never are. Does not reorder; returns the number of triangles added.
size_t refine_triangles(TriangleMesh& mesh, const std::vector<uint32_t>& marked, double area_fraction,
                        const std::vector<uint32_t>& unsplit_materials = {});

// Reorders the triangles of the mesh along a Morton (Z-order) curve of their centroids so that
// nearby patch ids are nearby in space (docs/DESIGN.md §2.1).
void morton_reorder(TriangleMesh& mesh);

}  // namespace metrolux
