#pragma once
// Which rays a caster may hand to Embree: Embree's own validity rule (kernels/common/ray.h,
// RayK::valid: |org|, |dir| components at most FLT_LARGE = 1.844e18, tnear and tfar not NaN)
// plus a non-zero direction. Debian's Embree aborts on a ray that fails it.
#include "metrolux/raycast/raycaster.h"

#include <cmath>

namespace metrolux {

// True if the ray can be cast: finite origin and direction (components within Embree's
// FLT_LARGE), a non-zero direction, and tnear, tfar not NaN (tfar may be +inf).
inline bool ray_is_castable(const Ray& ray) {
  constexpr float kLarge = 1.844e18f;
  auto ok = [](Vec3 v) {
    return std::abs(v.x) <= kLarge && std::abs(v.y) <= kLarge && std::abs(v.z) <= kLarge;
  };  // false for NaN as well
  return ok(ray.org) && ok(ray.dir) && dot(ray.dir, ray.dir) > 0.0f && !std::isnan(ray.tnear) && !std::isnan(ray.tfar);
}

}  // namespace metrolux
