#pragma once
// What a camera sees of the outside when sky portals are the only openings to the sky
// (docs/DESIGN.md §2.9): the solver lights nothing beyond the portals with the sky, so a view of
// the sky through another opening, or of surfaces beyond a portal, is worth a warning.
#include "metrolux/scene/camera.h"
#include "metrolux/world/world.h"

namespace metrolux {

struct PortalView {
  int rays = 0;           // camera rays cast (a 32 x 24 grid over the film)
  int sky_elsewhere = 0;  // that meet the sky without crossing a portal
  int beyond = 0;         // that cross a portal and then meet a surface (the outside)
};
// The grid's rays from the camera's eye; all zero without portals.
PortalView portal_view(const World& world, const Camera& camera);

}  // namespace metrolux
