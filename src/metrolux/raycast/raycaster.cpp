// RayCaster's default batch queries (raycaster.h).
#include "metrolux/raycast/raycaster.h"

namespace metrolux {

void RayCaster::intersect_many(std::span<const Ray> rays, std::span<Hit> hits, RayCoherence /*coherence*/) const {
  for (size_t i = 0; i < rays.size(); ++i) {
    hits[i] = Hit{};
    intersect(rays[i], hits[i]);
  }
}

void RayCaster::occluded_many(std::span<const Ray> rays, std::span<uint8_t> blocked) const {
  for (size_t i = 0; i < rays.size(); ++i) blocked[i] = occluded(rays[i]) ? 1 : 0;
}

}  // namespace metrolux
