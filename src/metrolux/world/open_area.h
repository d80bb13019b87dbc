#pragma once
// Buried regions at contacts: which parts of each patch side are open to the scene and which lie
// inside or under other geometry (the floor under a box resting on it, a wall behind a box pushed
// against it, the floor inside a table leg). The solver takes the buried parts out of both roles
// of a side (docs/DESIGN.md §4.1): source points y there shoot nothing and the side's power in the
// CDF counts its open area only; receiver radiance is the power received on the open part divided
// by the open area. The method and why it is exact where nothing touches are in open_area.cpp.
#include "metrolux/geometry/mesh.h"
#include "metrolux/raycast/raycaster.h"

#include <cstdint>
#include <vector>

namespace metrolux {

struct OpenAreaOptions {
  bool enabled = true;              // false: every side fully open (the solver as before)
  int probes = 8;                   // probe rays per cell; buried if at least 3/4 of them say so
  int max_cells_per_edge = 32;      // a patch is cut into n x n sub-triangles, n <= this
  long long cell_budget = 1 << 18;  // cells the large patches share (the area of one cell is
                                    // total area / budget); small patches get one cell
};

struct OpenAreaStats {
  size_t components = 0, closed_components = 0;
  size_t buried_sides = 0, partial_sides = 0;  // wholly / partly buried
  long long cells = 0, probe_rays = 0;
  double buried_area = 0;  // summed over sides
  double seconds = 0;
};

class OpenArea {
 public:
  // Every side open (the mask of a scene without contacts).
  explicit OpenArea(size_t patch_count = 0);
  // Classifies the sub-cells of both sides of every triangle of `mesh` with probe rays cast by
  // `caster` (built over the same mesh). emits[t]: triangle t emits from some side.
  // scene_scale: the bounding-box diagonal. Deterministic; multi-threaded.
  OpenArea(const TriangleMesh& mesh, const RayCaster& caster, const std::vector<bool>& emits, float scene_scale,
           const OpenAreaOptions& options);

  // Open area of side s (side_index(patch, front)) over the patch's area, in [0, 1]: the
  // fraction of its sub-cells that are open (sub-cells have equal area).
  float fraction(size_t side) const { return fraction_[side]; }
  // True if the point at barycentrics (b1, b2) of side s's patch lies in an open sub-cell.
  bool open(size_t side, float b1, float b2) const;
  // Sub-cells per edge of the patch (its mask has n * n sub-triangles).
  int cells_per_edge(size_t patch) const;
  const OpenAreaStats& stats() const { return stats_; }
  // Bytes of the fractions and masks (capacity).
  size_t memory_bytes() const;

  // Sub-triangle of the n x n barycentric grid that contains (b1, b2): index (j * n + i) * 2 +
  // (upper ? 1 : 0) of the cell in column i, row j (bits of unused indices stay 0).
  static uint32_t cell_of(int n, float b1, float b2);
  // Barycentrics (b1, b2) of the centroid of cell `index` (as returned by cell_of).
  static std::pair<float, float> cell_centroid(int n, uint32_t index);

 private:
  // The patch's index in multi_patches_, or -1 if it has one cell.
  long long multi_index(size_t patch) const;
  std::vector<float> fraction_;  // per side
  // Patches of more than one cell, ascending (few: the large ones), with their cells per edge
  // and the first word of their masks (front side's, then back side's) in mask_words_.
  std::vector<uint32_t> multi_patches_;
  std::vector<uint8_t> multi_cells_per_edge_;
  std::vector<uint32_t> multi_mask_offset_;
  std::vector<uint64_t> mask_words_;  // bit set = open
  OpenAreaStats stats_;
};

}  // namespace metrolux
