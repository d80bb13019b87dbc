#pragma once
// Point and spot lights (docs/DESIGN.md §2.7): delta lights at a position, found only by
// next-event estimation (no ray hits them). Their intensity is radiant intensity (W/sr in scene
// units; glTF KHR_lights_punctual's candela, taken as the scene's unit), so a surface at
// distance r whose normal is at angle theta to the light receives E = I cos(theta) / r^2.
//
// A spot shines around `axis` with glTF's smooth falloff (the KHR_lights_punctual reference):
//     t = clamp((cos a - cos outer) / max(0.001, cos inner - cos outer), 0, 1),  I(w) = I t^2,
// a the angle between w and the axis, inner and outer the cone half-angles (glTF's
// innerConeAngle, outerConeAngle; defaults 0 and 45 degrees). A point light is a spot with no
// cone: I(w) = I in every direction.
#include "metrolux/math/vec.h"

#include <string>

namespace metrolux {

struct PointLight {
  std::string name;  // for messages ("--light[0]", "lights[2]", ...)
  Vec3 position{0, 0, 0};
  Rgb intensity{0.0f};  // W/sr (along the axis for a spot)
  bool spot = false;
  Vec3 axis{0, 0, -1};                        // unit; a spot's direction
  float inner_deg = 0.0f, outer_deg = 45.0f;  // a spot's cone half-angles, 0 <= inner < outer <= 90

  // The falloff toward unit direction w (from the light): 1 for a point light; t^2 above.
  float falloff(Vec3 w) const {
    if (!spot) return 1.0f;
    const float ci = std::cos(inner_deg * kPi / 180.0f), co = std::cos(outer_deg * kPi / 180.0f);
    float t = (dot(w, axis) - co) / std::max(0.001f, ci - co);
    t = std::clamp(t, 0.0f, 1.0f);
    return t * t;
  }
  // Radiant intensity toward unit direction w (from the light).
  Rgb intensity_toward(Vec3 w) const { return intensity * falloff(w); }
  // Power int I(w) dw: 4 pi I for a point light, 2 pi I ((1 - cos inner) + (cos inner - cos
  // outer) / 3) for a spot (the t^2 falloff is quadratic in cos a).
  Rgb power() const {
    if (!spot) return intensity * (4.0f * kPi);
    const float ci = std::cos(inner_deg * kPi / 180.0f), co = std::cos(outer_deg * kPi / 180.0f);
    return intensity * (2.0f * kPi * ((1.0f - ci) + (ci - co) / 3.0f));
  }
};

// Throws Error naming light.name if the position or intensity is not finite, the intensity is
// negative or all zero, or a spot's axis is zero or its cone angles are outside
// 0 <= inner < outer <= 90 degrees. Normalises the axis.
void check_point_light(PointLight& light);

}  // namespace metrolux
