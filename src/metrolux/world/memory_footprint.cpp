#include "metrolux/world/memory_footprint.h"

#include <sys/resource.h>

#include <cmath>

namespace metrolux {

uint64_t MemoryFootprint::total_bytes() const {
  uint64_t sum = 0;
  for (const MemoryPart& p : parts) sum += p.bytes;
  return sum;
}

double MemoryFootprint::bytes_per_patch() const {
  return patches > 0 ? static_cast<double>(total_bytes()) / static_cast<double>(patches) : 0.0;
}

MemoryFootprint memory_footprint(const World& world, double solver_bytes_per_patch) {
  MemoryFootprint m;
  m.patches = world.patch_count();
  m.parts = {
      {"mesh", world.mesh().memory_bytes()},
      {"patch frames", world.frame_bytes()},
      {"shading normals", world.shading_normal_bytes()},
      {"open area", world.open_area().memory_bytes()},
      {"bvh", world.caster().memory_bytes()},
      {"solver state", static_cast<uint64_t>(std::llround(solver_bytes_per_patch * static_cast<double>(m.patches)))}};
  // A textured scene's decoded textures (their mip pyramids) and per-patch tints.
  if (!world.scene().textures.empty())
    m.parts.push_back({"textures", world.scene().textures.memory_bytes() + world.textures().memory_bytes()});
  return m;
}

uint64_t peak_rss_bytes() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return static_cast<uint64_t>(usage.ru_maxrss) * 1024;  // Linux: kilobytes
}

}  // namespace metrolux
