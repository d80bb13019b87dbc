// RayCaster's default batch query (raycaster.h).
#include "metrolux/raycast/raycaster.h"

namespace metrolux {

void RayCaster::intersect_many(std::span<const Ray> rays, std::span<Hit> hits) const {
  for (size_t i = 0; i < rays.size(); ++i) {
    hits[i] = Hit{};
    intersect(rays[i], hits[i]);
  }
}

}  // namespace metrolux
