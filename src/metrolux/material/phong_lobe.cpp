// The modified Phong lobe (ALGORITHM.md §1; Lafortune & Willems 1994): value, sampling, density.
#include "metrolux/material/brdf.h"

#include "metrolux/math/frame.h"

#include <cmath>

namespace metrolux {

namespace {
constexpr float kInv2Pi = 0.5f * kInvPi;

// cos^n for c in (0, 1]; n = 0 gives 1.
inline float pow_positive(float c, float exponent) { return std::pow(std::min(c, 1.0f), exponent); }
}  // namespace

float phong_lobe(float exponent, Vec3 wi, Vec3 wo) {
  if (wi.z <= 0 || wo.z <= 0) return 0.0f;
  // dot(reflect(wi), wo) = 2 wi.z wo.z - dot(wi, wo): symmetric in (wi, wo) bit for bit.
  float cos_alpha = 2.0f * wi.z * wo.z - dot(wi, wo);
  if (cos_alpha <= 0) return 0.0f;
  return (exponent + 2.0f) * kInv2Pi * pow_positive(cos_alpha, exponent);
}

Vec3 sample_phong_lobe(float exponent, Vec3 axis, float u1, float u2) {
  // cos(alpha) = u1^(1/(n+1)); 1 - cos(alpha) = -expm1(log(u1)/(n+1)) keeps sin(alpha) accurate
  // when the lobe is narrow (1 - cos ~ 1/n far below float resolution near 1).
  float one_minus_cos = u1 > 0 ? -std::expm1(std::log(u1) / (exponent + 1.0f)) : 1.0f;
  one_minus_cos = std::clamp(one_minus_cos, 0.0f, 1.0f);
  float cos_alpha = 1.0f - one_minus_cos;
  float sin_alpha = std::sqrt(one_minus_cos * (2.0f - one_minus_cos));
  float phi = 2.0f * kPi * u2;
  Frame frame(axis);
  return frame.to_world({sin_alpha * std::cos(phi), sin_alpha * std::sin(phi), cos_alpha});
}

float phong_lobe_pdf_w(float exponent, Vec3 axis, Vec3 w) {
  float cos_alpha = dot(axis, w);
  if (cos_alpha <= 0) return 0.0f;
  return (exponent + 1.0f) * kInv2Pi * pow_positive(cos_alpha, exponent);
}

}  // namespace metrolux
