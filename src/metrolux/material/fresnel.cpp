// Fresnel reflectance of dielectrics and conductors (material/fresnel.h).
#include "metrolux/material/fresnel.h"

#include <algorithm>
#include <cmath>

namespace metrolux {

float fresnel_dielectric(float cos_i, float eta, float* cos_t) {
  cos_i = std::clamp(cos_i, 0.0f, 1.0f);
  const float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0f) {
    if (cos_t) *cos_t = 0.0f;
    return 1.0f;
  }
  const float ct = std::sqrt(1.0f - sin2_t);
  if (cos_t) *cos_t = ct;
  const float rs = (cos_i - eta * ct) / (cos_i + eta * ct);
  const float rp = (eta * cos_i - ct) / (eta * cos_i + ct);
  return std::clamp(0.5f * (rs * rs + rp * rp), 0.0f, 1.0f);
}

Rgb fresnel_conductor(float cos_i, Rgb eta, Rgb k) {
  const float c = std::clamp(cos_i, 0.0f, 1.0f), c2 = c * c, s2 = 1.0f - c2;
  Rgb out;
  for (int ch = 0; ch < 3; ++ch) {
    const float e2 = eta[ch] * eta[ch], k2 = k[ch] * k[ch];
    const float t0 = e2 - k2 - s2;
    const float a2b2 = std::sqrt(std::max(0.0f, t0 * t0 + 4.0f * e2 * k2));
    const float t1 = a2b2 + c2;
    const float a = std::sqrt(std::max(0.0f, 0.5f * (a2b2 + t0)));
    const float t2 = 2.0f * c * a;
    const float rs = (t1 - t2) / std::max(t1 + t2, 1e-20f);
    const float t3 = c2 * a2b2 + s2 * s2;
    const float t4 = t2 * s2;
    const float rp = rs * (t3 - t4) / std::max(t3 + t4, 1e-20f);
    out[ch] = std::clamp(0.5f * (rs + rp), 0.0f, 1.0f);
  }
  return out;
}

double diffuse_fresnel(double eta) {
  const int n = 4096;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double mu2 = (i + 0.5) / n;  // d(mu^2) = 2 mu dmu
    sum += fresnel_dielectric(static_cast<float>(std::sqrt(mu2)), static_cast<float>(eta));
  }
  return sum / n;
}

bool refract(Vec3 w, Vec3 n, float eta, Vec3& wt) {
  const float cos_i = dot(w, n);
  const float sin2_t = std::max(0.0f, 1.0f - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0f) return false;
  const float cos_t = std::sqrt(1.0f - sin2_t);
  wt = normalize(-w / eta + (cos_i / eta - cos_t) * n);
  return true;
}

}  // namespace metrolux
