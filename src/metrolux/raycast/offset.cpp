// Self-intersection avoidance by a normal offset (raycaster.h).
//
// A hit point carries rounding error of a few ulps of its largest coordinate (it is computed
// from float vertices or from org + t dir), and Embree evaluates the triangle's plane relative
// to the ray origin with error of a few ulps of the scene's extent. The offset therefore has two
// terms: kScaleFraction of the scene diagonal (about 80 ulps of the extent, so a grazing ray
// from a point at the origin's side of the plane never finds its own triangle), and kUlps ulps
// of max |p| (for geometry far from the origin, where coordinates themselves are coarse). At
// 1e-5 of the diagonal the gap is far below anything visible (5.5e-3 in the 550-unit Cornell
// box, 1.5e-6 m on the 0.15 m bunny), so it leaks no light through corners in practice.
#include "metrolux/raycast/raycaster.h"

#include <cfloat>

namespace metrolux {

namespace {
constexpr float kScaleFraction = 1e-5f;
constexpr float kUlps = 16.0f;
}  // namespace

Vec3 offset_origin(Vec3 p, Vec3 ng, Vec3 toward, float scene_scale) {
  float eps = kScaleFraction * std::abs(scene_scale) + kUlps * FLT_EPSILON * max_abs_component(p);
  float side = dot(toward, ng) < 0.0f ? -1.0f : 1.0f;
  return p + ng * (side * eps);
}

}  // namespace metrolux

namespace metrolux {

float surface_tnear(Vec3 p) { return kUlps * FLT_EPSILON * max_abs_component(p); }

}  // namespace metrolux
