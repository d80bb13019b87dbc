#pragma once
// Fresnel reflectance of smooth interfaces (unpolarised light), the factor every BSDF with a
// dielectric or metallic interface shares (material/bsdf.h).
#include "metrolux/math/vec.h"

#include <algorithm>

namespace metrolux {

// Reflectance of a dielectric interface for light arriving at cosine cos_i (>= 0, measured on
// the side it arrives from) when the index on the far side over the index on the arrival side
// is eta (> 0; 1.5 for air -> glass, 1/1.5 for glass -> air). Returns R in [0, 1]; 1 under
// total internal reflection. If cos_t is given it receives the cosine of the refracted
// direction (>= 0; 0 under total internal reflection).
float fresnel_dielectric(float cos_i, float eta, float* cos_t = nullptr);

// Reflectance of a conductor of complex index eta + i k (per channel) seen from a dielectric of
// index 1, at cosine cos_i in [0, 1] (the exact unpolarised formula; pbrt-v3 FrConductor's).
// Returns per-channel R in [0, 1].
Rgb fresnel_conductor(float cos_i, Rgb eta, Rgb k);

// Schlick's approximation f0 + (1 - f0)(1 - cos)^5 (glTF's metallic-roughness Fresnel).
inline Rgb fresnel_schlick(Rgb f0, float cos_i) {
  const float m = std::clamp(1.0f - cos_i, 0.0f, 1.0f), m2 = m * m, m5 = m2 * m2 * m;
  return f0 + (Rgb(1.0f) - f0) * m5;
}

// Cosine-weighted hemispherical average 2 ∫ fresnel_dielectric(mu, eta) mu dmu over [0, 1]
// (in double, 4096-step midpoint rule in mu^2; absolute error < 1e-6). For eta < 1 it includes
// the total internal reflection beyond the critical angle.
double diffuse_fresnel(double eta);

// Refraction of the unit direction w (pointing away from the surface on the +z side of
// the unit normal n, dot(w, n) > 0) into the far side of index ratio eta (far over near).
// Returns false under total internal reflection; else wt is the unit refracted direction
// (dot(wt, n) < 0).
bool refract(Vec3 w, Vec3 n, float eta, Vec3& wt);

}  // namespace metrolux
