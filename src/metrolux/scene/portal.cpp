#include "metrolux/scene/portal.h"

#include "metrolux/util/error.h"

#include <cmath>

namespace metrolux {

Portal make_portal(const std::array<Vec3, 4>& c, const std::string& name) {
  for (const Vec3& p : c)
    if (!is_finite(p)) fail("{}: a corner is not finite", name);
  Portal portal;
  portal.name = name;
  portal.corner = c[0];
  portal.edge1 = c[1] - c[0];
  portal.edge2 = c[3] - c[0];
  const float size = std::max(length(portal.edge1), length(portal.edge2));
  if (!(size > 0) || !(length(portal.edge1) > 1e-6f * size) || !(length(portal.edge2) > 1e-6f * size) ||
      !(portal.area() > 1e-6f * size * size))
    fail("{}: the quad is degenerate (its corners must span a parallelogram of non-zero area)", name);
  const Vec3 opposite = c[1] + c[3] - c[0];
  if (length(c[2] - opposite) > 1e-3f * size)
    fail(
        "{}: the corners are not a planar parallelogram in order around it (corner 3 is {} from "
        "corner 2 + corner 4 - corner 1)",
        name, length(c[2] - opposite));
  return portal;
}

std::vector<Portal> portals_from_numbers(std::span<const float> v, const std::string& name) {
  if (v.empty() || v.size() % 12 != 0)
    fail("{}: expected 12 numbers per portal (four corners X,Y,Z in order around it), got {}", name, v.size());
  std::vector<Portal> portals;
  for (size_t i = 0; i < v.size(); i += 12) {
    std::array<Vec3, 4> c;
    for (size_t k = 0; k < 4; ++k) c[k] = Vec3{v[i + 3 * k], v[i + 3 * k + 1], v[i + 3 * k + 2]};
    portals.push_back(make_portal(c, v.size() == 12 ? name : name + "[" + std::to_string(i / 12) + "]"));
  }
  return portals;
}

}  // namespace metrolux
