#pragma once
// Sky portals (docs/DESIGN.md §2.9): planar parallelograms that cover the openings (windows,
// doors) through which the environment's light enters an interior. They are not geometry: no ray
// meets them. The solver starts the environment's rays on them (world/sky_portals.h).
#include "metrolux/math/vec.h"

#include <array>
#include <span>
#include <string>
#include <vector>

namespace metrolux {

struct Portal {
  std::string name;      // for messages ("--portal[0]", "portals[1]", ...)
  Vec3 corner{0, 0, 0};  // corner 0
  Vec3 edge1{0, 0, 0};   // corner 1 - corner 0
  Vec3 edge2{0, 0, 0};   // corner 3 - corner 0 (corner 2 = corner 0 + edge1 + edge2)
  // A unit normal of the plane (edge1 x edge2; which side is inside is found from the scene).
  Vec3 normal() const { return normalize(cross(edge1, edge2)); }
  float area() const { return length(cross(edge1, edge2)); }
};

// The portal with the four corners c[0..3] in order around it (either way round). Throws Error
// naming `name` if a corner is not finite, the quad is degenerate (an edge or the area is zero
// against the quad's size) or it is not a planar parallelogram (corner 2 farther than 1e-3 of its
// size from c[1] + c[3] - c[0]).
Portal make_portal(const std::array<Vec3, 4>& c, const std::string& name);

// Portals from numbers, 12 per portal (four corners X,Y,Z each), named `name`[i]. Throws Error
// naming `name` if the count is zero or not a multiple of 12, or a portal is bad (make_portal).
std::vector<Portal> portals_from_numbers(std::span<const float> v, const std::string& name);

}  // namespace metrolux
