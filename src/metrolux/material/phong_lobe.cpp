// The modified Phong lobe (docs/DESIGN.md §2.2; Lafortune & Willems 1994): value, sampling, density.
#include "metrolux/material/brdf.h"

#include "metrolux/math/frame.h"

#include <cmath>

namespace metrolux {

namespace {
constexpr float kInv2Pi = 0.5f * kInvPi;
// Up to 2n = 2^15 (n <= 16384, covering the exponents the scene loaders clamp to, <= 1e4): at
// most 15 squarings and 15 products, each adding its rounding to a relative error that doubles
// per squaring, so <= ~2n ulp of double (4e-12 at n = 1e4), far below float resolution.
constexpr double kLobePowerSquaringMaxTwice = 32768;

// Directions arrive as float vectors whose length is 1 only to ~1e-7; cos^n amplifies that by n
// (a 2e-8 deficit is a 2e-5 loss of density at n = 1000, 1e-3 at n = 1e5). So the cosine is
// normalised by the lengths and raised to the power in double (products of floats are exact).
inline double dot_d(Vec3 a, Vec3 b) { return double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z; }
inline double normalized_cos(double dot_ab, Vec3 a, Vec3 b) {
  return std::min(1.0, dot_ab / std::sqrt(dot_d(a, a) * dot_d(b, b)));
}
}  // namespace

double lobe_power(double x, double n) {
  const double twice = 2.0 * n;
  if (twice >= 0 && twice <= kLobePowerSquaringMaxTwice && twice == std::floor(twice)) {
    auto k = static_cast<unsigned>(twice);
    double result = (k & 1) ? std::sqrt(x) : 1.0;
    double base = x;
    for (k >>= 1; k != 0; k >>= 1) {
      if (k & 1) result *= base;
      base *= base;
    }
    return result;
  }
  return std::pow(x, n);
}

float phong_lobe(float exponent, Vec3 wi, Vec3 wo) {
  if (wi.z <= 0 || wo.z <= 0) return 0.0f;
  // dot(reflect(wi), wo) = 2 wi.z wo.z - dot(wi, wo): symmetric in (wi, wo) bit for bit.
  double cos_alpha = normalized_cos(2.0 * wi.z * wo.z - dot_d(wi, wo), wi, wo);
  if (cos_alpha <= 0) return 0.0f;
  return (exponent + 2.0f) * kInv2Pi * static_cast<float>(lobe_power(cos_alpha, double(exponent)));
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
  double cos_alpha = normalized_cos(dot_d(axis, w), axis, w);
  if (cos_alpha <= 0) return 0.0f;
  return (exponent + 1.0f) * kInv2Pi * static_cast<float>(lobe_power(cos_alpha, double(exponent)));
}

}  // namespace metrolux
