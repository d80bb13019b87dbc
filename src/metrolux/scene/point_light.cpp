#include "metrolux/scene/point_light.h"

#include "metrolux/util/error.h"

#include <cmath>

namespace metrolux {

void check_point_light(PointLight& light) {
  const std::string& n = light.name;
  if (!is_finite(light.position)) fail("{}: the light's position must be finite", n);
  const Rgb I = light.intensity;
  if (!(I.r >= 0 && I.g >= 0 && I.b >= 0) || !is_finite(I) || !(max_component(I) > 0))
    fail("{}: the intensity must be finite, >= 0 and not all zero (got {},{},{})", n, I.r, I.g, I.b);
  if (!light.spot) return;
  const float len = length(light.axis);
  if (!(len > 0) || !std::isfinite(len)) fail("{}: the spot's direction must be a non-zero finite vector", n);
  light.axis = light.axis / len;
  if (!(light.inner_deg >= 0 && light.inner_deg < light.outer_deg && light.outer_deg <= 90))
    fail("{}: the spot's cone angles must satisfy 0 <= inner < outer <= 90 degrees (got inner {}, outer {})", n,
         light.inner_deg, light.outer_deg);
}

}  // namespace metrolux
