#include "metrolux/world/portal_view.h"

namespace metrolux {

PortalView portal_view(const World& world, const Camera& camera) {
  PortalView v;
  const SkyPortals& portals = world.portals();
  if (portals.empty()) return v;
  constexpr int kW = 32, kH = 24;
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i) {
      const float px = (i + 0.5f) / kW * static_cast<float>(camera.width);
      const float py = (j + 0.5f) / kH * static_cast<float>(camera.height);
      const Vec3 d = normalize(camera.ray_direction(px, py));
      ++v.rays;
      Hit hit;
      if (!world.caster().intersect(Ray{camera.eye, d}, hit)) continue;
      const bool crossed = portals.segment_crosses_any(camera.eye, d, hit.t);
      if (world.is_sky(hit.prim) && !crossed) ++v.sky_elsewhere;
      if (!world.is_sky(hit.prim) && crossed) ++v.beyond;
    }
  return v;
}

}  // namespace metrolux
