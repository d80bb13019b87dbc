// g_n and h_n of the modified Phong lobe (docs/DESIGN.md §2.2: tabulated once per exponent) by
// deterministic quadrature, and their tables.
//
// Frame: the lobe axis r = reflect(wi) has r.z = c = cos_i, sin_i = s. A direction at angle alpha
// from r and azimuth phi around it (phi = 0 toward the normal) has
//   cos(theta) = mu c + sqrt(1 - mu^2) s cos(phi),   mu = cos(alpha),
// and the lobe depends on mu only. So every integral reduces to ∫ F(mu) K(mu) dmu with
//   K(mu) = ∫_0^{2pi} max(0, A + B cos phi) dphi,  A = mu c, B = sqrt(1 - mu^2) s,
//         = 2 pi A                     if A >= B   (mu >= s: the whole ring is above the horizon)
//         = 2 (A phi0 + B sin phi0)    phi0 = acos(-A/B), otherwise (mu >= 0 here, so A > -B).
// K is linear in mu on [s, 1] (done analytically) and has a (s - mu)^(3/2) term at mu = s.
#include "metrolux/material/brdf.h"

#include "metrolux/util/error.h"

#include <array>
#include <cmath>
#include <numbers>

namespace metrolux {

namespace {
constexpr double kPiD = std::numbers::pi;
constexpr int kGaussPoints = 16;
constexpr int kPanels = 2;

struct GaussLegendre {
  std::array<double, kGaussPoints> x{}, w{};
  GaussLegendre() {  // Newton on the Legendre recurrence (Numerical Recipes gauleg)
    constexpr int n = kGaussPoints;
    for (int i = 0; i < n; ++i) {
      double z = std::cos(kPiD * (i + 0.75) / (n + 0.5)), dp = 1;
      for (int iter = 0; iter < 100; ++iter) {
        double p1 = 1, p2 = 0;
        for (int j = 0; j < n; ++j) {
          double p3 = p2;
          p2 = p1;
          p1 = ((2 * j + 1) * z * p2 - j * p3) / (j + 1);
        }
        dp = n * (z * p1 - p2) / (z * z - 1);
        double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-15) break;
      }
      x[i] = z;
      w[i] = 2 / ((1 - z * z) * dp * dp);
    }
  }
};
const GaussLegendre& gauss_legendre() {
  static const GaussLegendre rule;
  return rule;
}

// Composite Gauss-Legendre of f over [a, b].
template <class F>
double integrate(double a, double b, F f) {
  if (!(b > a)) return 0;
  const GaussLegendre& gl = gauss_legendre();
  double h = (b - a) / kPanels, sum = 0;
  for (int p = 0; p < kPanels; ++p) {
    double mid = a + (p + 0.5) * h;
    for (int i = 0; i < kGaussPoints; ++i) sum += gl.w[i] * f(mid + 0.5 * h * gl.x[i]);
  }
  return sum * 0.5 * h;
}

// ∫_a^b mu^n f(mu) dmu, 0 <= a <= b <= 1, by t = mu^(n+1) (the weight becomes dt/(n+1), smooth
// however large n is).
template <class F>
double integrate_power(double n, double a, double b, F f) {
  double m = n + 1;
  double ta = std::pow(a, m), tb = std::pow(b, m);
  return integrate(ta, tb, [&](double t) { return f(std::pow(t, 1 / m)); }) / m;
}

double ring_cosine(double mu, double c, double s) {  // K(mu) above
  double A = mu * c, B = std::sqrt(std::max(0.0, 1 - mu * mu)) * s;
  if (A >= B) return 2 * kPiD * A;
  if (A <= -B) return 0;
  double x = A / B;
  return 2 * (A * std::acos(-x) + B * std::sqrt(std::max(0.0, 1 - x * x)));
}
}  // namespace

GlossyAlbedo glossy_albedo_quadrature(double n, double cos_i) {
  double c = std::clamp(cos_i, 0.0, 1.0);
  double s = std::sqrt(std::max(0.0, 1 - c * c));
  double lobe_scale = (n + 2) / (2 * kPiD);  // lobe = lobe_scale mu^n for mu > 0
  auto K = [c, s](double mu) { return ring_cosine(mu, c, s); };

  // g = ∫_0^1 lobe K dmu; on [s, 1] K = 2 pi c mu: lobe_scale 2 pi c (1 - s^(n+2))/(n+2).
  GlossyAlbedo out;
  out.g = c * (1 - std::pow(s, n + 2)) + lobe_scale * integrate_power(n, 0, s, K);

  // h = 2 ∫_{lobe > g/pi} (lobe - g/pi) K dmu (the signed integral is 0). The lobe increases in
  // mu and lobe(1) = lobe_scale >= 1/pi >= g/pi, so the set is mu > mu_c, lobe(mu_c) = g/pi.
  double mu_c = n > 0 ? std::pow(std::min(1.0, 2 * out.g / (n + 2)), 1 / n) : 0.0;
  double m = std::max(mu_c, s);
  double lobe_k = lobe_scale * 2 * kPiD * c * (1 - std::pow(m, n + 2)) / (n + 2);  // ∫_m^1 lobe K
  double k = kPiD * c * (1 - m * m);                                               // ∫_m^1 K
  if (mu_c < s) {
    lobe_k += lobe_scale * integrate_power(n, mu_c, s, K);
    k += integrate(mu_c, s, K);
  }
  out.h = std::max(0.0, 2 * (lobe_k - out.g / kPiD * k));
  return out;
}

GlossyTable::GlossyTable(float exponent, int resolution) : exponent_(exponent) {
  if (!(exponent >= 0) || !std::isfinite(exponent)) fail("GlossyTable: invalid Phong exponent {}", exponent);
  if (resolution < 2) fail("GlossyTable: resolution {} < 2", resolution);
  g_.resize(resolution);
  h_.resize(resolution);
  nodes_.resize(resolution);
  const int last = resolution - 1;
  for (int k = 0; k < resolution; ++k) {
    const float xf = float(k) / float(last);
    nodes_[k] = xf * xf;
    double x = double(k) / (resolution - 1);
    GlossyAlbedo a = glossy_albedo_quadrature(exponent, x * x);
    g_[k] = static_cast<float>(std::min(a.g, 1.0));
    h_[k] = static_cast<float>(a.h);
  }
}

}  // namespace metrolux
