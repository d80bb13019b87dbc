// GGX distribution, Smith masking and visible-normal sampling (material/microfacet.h).
#include "metrolux/material/microfacet.h"

#include <algorithm>
#include <cmath>

namespace metrolux {

float Ggx::D(Vec3 m) const {
  if (!(m.z > 0)) return 0.0f;
  const float a2 = alpha * alpha;
  const float z2 = m.z * m.z / dot(m, m);
  const float t = z2 * (a2 - 1.0f) + 1.0f;
  return a2 / (kPi * t * t);
}

float Ggx::lambda(Vec3 w) const {
  const float z2 = w.z * w.z;
  const float xy2 = std::max(0.0f, w.x * w.x + w.y * w.y);
  if (!(z2 > 0)) return 1e30f;
  const float a2tan2 = alpha * alpha * xy2 / z2;
  return 0.5f * (std::sqrt(1.0f + a2tan2) - 1.0f);
}

float Ggx::visible_pdf(Vec3 wo, Vec3 m) const {
  const float c = dot(wo, m);
  if (!(c > 0) || !(wo.z > 0)) return 0.0f;
  return G1(wo) * c * D(m) / wo.z;
}

Vec3 Ggx::sample_visible(Vec3 wo, float u1, float u2) const {
  // Heitz 2018, "Sampling the GGX distribution of visible normals": stretch to the hemisphere
  // configuration, sample the projected disk, unstretch.
  const Vec3 vh = normalize(Vec3{alpha * wo.x, alpha * wo.y, wo.z});
  const float len2 = vh.x * vh.x + vh.y * vh.y;
  const Vec3 t1 = len2 > 0 ? Vec3{-vh.y, vh.x, 0.0f} / std::sqrt(len2) : Vec3{1.0f, 0.0f, 0.0f};
  const Vec3 t2 = cross(vh, t1);
  const float r = std::sqrt(u1), phi = 2.0f * kPi * u2;
  const float p1 = r * std::cos(phi);
  const float s = 0.5f * (1.0f + vh.z);
  const float p2 = (1.0f - s) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + s * r * std::sin(phi);
  const Vec3 nh = p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2)) * vh;
  return normalize(Vec3{alpha * nh.x, alpha * nh.y, std::max(1e-7f, nh.z)});
}

}  // namespace metrolux
