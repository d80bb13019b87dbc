#pragma once
// Warps from the unit square, with their densities. Densities carry their measure in the name:
// pdf_w per unit solid angle, pdf_a per unit area.
#include "metrolux/math/vec.h"

#include <utility>

namespace metrolux {

// Cosine-weighted direction on the hemisphere around +z (Malley's method).
// Returns a unit vector; its density is cosine_hemisphere_pdf_w(result.z) = cos/pi.
inline Vec3 sample_cosine_hemisphere(float u1, float u2) {
  float r = std::sqrt(u1);
  float phi = 2.0f * kPi * u2;
  float z = std::sqrt(std::max(0.0f, 1.0f - u1));
  return {r * std::cos(phi), r * std::sin(phi), z};
}
inline float cosine_hemisphere_pdf_w(float cos_theta) { return cos_theta > 0 ? cos_theta * kInvPi : 0.0f; }

// Uniform point on a triangle as barycentrics (b1, b2) of vertices 1 and 2 (Heitz 2019's
// low-distortion map is not needed; the square-root map keeps nearby u nearby, which the
// Metropolis small steps want). Density 1/area.
inline std::pair<float, float> sample_uniform_triangle(float u1, float u2) {
  float su = std::sqrt(u1);
  return {su * (1.0f - u2), su * u2};
}

// Power heuristic (beta = 2) weight of technique a against b, both densities in the same measure.
inline float power_heuristic(float pdf_a_tech, float pdf_b_tech) {
  float a2 = pdf_a_tech * pdf_a_tech, b2 = pdf_b_tech * pdf_b_tech;
  return a2 + b2 > 0 ? a2 / (a2 + b2) : 0.0f;
}

}  // namespace metrolux
