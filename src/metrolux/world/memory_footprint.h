#pragma once
// The memory figure of a solve: what `metrolux info`, the stats JSON (bytes_per_patch, memory)
// and `metrolux bench scale` report, computed in one place from the containers themselves
// (their capacity), the ray caster's own count of what Embree allocated, and the solver's state
// per patch (solver/solver_memory.h). Peak RSS, measured by the operating system, is reported
// beside it by the commands that run a solve.
#include "metrolux/world/world.h"

#include <cstdint>
#include <string>
#include <vector>

namespace metrolux {

struct MemoryPart {
  std::string name;  // "mesh", "patch frames", "shading normals", "open area", "bvh", "solver state"
  uint64_t bytes = 0;
};

struct MemoryFootprint {
  size_t patches = 0;
  std::vector<MemoryPart> parts;
  uint64_t total_bytes() const;
  // total_bytes() / patches (0 for no patches).
  double bytes_per_patch() const;
};

// The world's parts (mesh vertices, normals, indices and material ids; per-patch frames; stored
// corner normals; open-area fractions and masks; the caster's BVH and any buffer copies)
// followed by "solver state": solver_bytes_per_patch times the patch count (rounded to a byte),
// and for a scene with textures "textures" (their decoded pyramids and the per-patch tints).
MemoryFootprint memory_footprint(const World& world, double solver_bytes_per_patch);

// The most resident memory this process has held so far (getrusage ru_maxrss), in bytes.
uint64_t peak_rss_bytes();

}  // namespace metrolux
