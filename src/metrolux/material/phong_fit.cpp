// The solver's diffuse + Phong representation of an exact material (material/phong_fit.h).
#include "metrolux/material/phong_fit.h"

#include "metrolux/material/brdf.h"
#include "metrolux/material/microfacet.h"
#include "metrolux/math/kronecker.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

namespace metrolux {
namespace {

// Quasi-Monte Carlo quadrature of sample() over 8 strata^2 points of the 3D Kronecker sequence
// (the lobe choice is a step in u_select: a grid of a few selection values would quantise a
// delta lobe's probability, e.g. lose a 4% Fresnel reflection entirely): the mean weight of the
// reflected (or transmitted) samples.
Rgb albedo(const BsdfParams& p, float cos_i, int strata, bool reflected) {
  BsdfParams q = p;
  prepare_bsdf(q);
  const float c = std::clamp(cos_i, 1e-4f, 1.0f);
  const Vec3 wo{std::sqrt(std::max(0.0f, 1.0f - c * c)), 0.0f, c};
  const float eta = p.ior;
  Rgbd sum;
  const uint64_t n = 8 * static_cast<uint64_t>(strata) * static_cast<uint64_t>(strata);
  for (uint64_t i = 0; i < n; ++i) {
    const std::array<float, 3> u = Kronecker<3>::point(i, {0.5f, 0.5f, 0.5f});
    BsdfSample b;
    if (!bsdf_sample(q, true, wo, u[0], u[1], u[2], b)) continue;
    if ((b.wi.z > 0) != reflected) continue;
    Rgb w = b.f * (std::abs(b.wi.z) / b.pdf_w);
    if (!reflected && q.type == BsdfType::dielectric) w = w * (eta * eta);
    sum += w;
  }
  return sum.to_rgb(1.0 / static_cast<double>(n));
}

float phong_exponent(float alpha) {
  if (alpha < kMinMicrofacetAlpha) return 1e4f;
  return std::clamp(2.0f / (alpha * alpha) - 2.0f, 1.0f, 1e4f);
}

// The specular part alone: the model with its diffuse part removed (nullopt: no specular part).
std::optional<BsdfParams> specular_part(const BsdfParams& p) {
  BsdfParams q = p;
  switch (p.type) {
    case BsdfType::lambert:
      return std::nullopt;
    case BsdfType::coated_diffuse:
      q.albedo = Rgb{0.0f};
      return q;
    case BsdfType::gltf_pbr:
      q.transmission = 1.0f;
      return q;  // the diffuse part becomes transmission
    default:
      return q;
  }
}

// The exact albedo at the solver's nodes, and the error left by interpolating it: max over the
// midpoints between nodes of |Lum(interpolated rho) - Lum(rho)|.
void fit_albedo_table(const BsdfParams& p, PhongFit& fit) {
  fit.albedo.resize(kSolverAlbedoNodes);
  for (int k = 0; k < kSolverAlbedoNodes; ++k)
    fit.albedo[static_cast<size_t>(k)] = reflection_albedo(p, solver_albedo_node(k), 16);
  for (int k = 0; k + 1 < kSolverAlbedoNodes; ++k) {
    const float c = 0.5f * (solver_albedo_node(k) + solver_albedo_node(k + 1));
    const float table = luminance(interpolate_solver_albedo(fit.albedo, c));
    fit.table_error = std::max(fit.table_error, std::abs(table - luminance(reflection_albedo(p, c, 16))));
  }
}

}  // namespace

Rgb interpolate_solver_albedo(const std::vector<Rgb>& table, float cos_i) {
  const float c = std::clamp(cos_i, 0.0f, 1.0f);
  constexpr int last = kSolverAlbedoNodes - 1;
  int k = std::min(static_cast<int>(std::sqrt(c) * static_cast<float>(last)), last - 1);
  // sqrt rounding can put c just outside [c_k, c_k+1]; step to the right interval.
  if (k > 0 && c < solver_albedo_node(k)) --k;
  if (k < last - 1 && c > solver_albedo_node(k + 1)) ++k;
  const float c0 = solver_albedo_node(k), c1 = solver_albedo_node(k + 1);
  const float w = std::clamp((c - c0) / (c1 - c0), 0.0f, 1.0f);
  const Rgb& a = table[static_cast<size_t>(k)];
  const Rgb& b = table[static_cast<size_t>(k + 1)];
  return Rgb{std::lerp(a.r, b.r, w), std::lerp(a.g, b.g, w), std::lerp(a.b, b.b, w)};
}

Rgb reflection_albedo(const BsdfParams& params, float cos_i, int strata) { return albedo(params, cos_i, strata, true); }
Rgb transmission_albedo(const BsdfParams& params, float cos_i, int strata) {
  return albedo(params, cos_i, strata, false);
}

PhongFit fit_phong(const BsdfParams& p) {
  PhongFit fit;
  fit.exponent = phong_exponent(p.alpha);
  if (p.type == BsdfType::lambert) {
    fit.kd = p.albedo;
    fit.exponent = 1.0f;
    return fit;
  }
  const GlossyTable table(fit.exponent);
  const std::optional<BsdfParams> spec = specular_part(p);
  // Cosine-weighted means over mu^2 in [0, 1] (midpoint nodes).
  constexpr int kNodes = 12;
  Rgbd total, specular;
  double g_mean = 0;
  std::array<Rgb, kNodes> rho{};
  std::array<float, kNodes> cosines{};
  for (int i = 0; i < kNodes; ++i) {
    const float c = std::sqrt((static_cast<float>(i) + 0.5f) / kNodes);
    cosines[static_cast<size_t>(i)] = c;
    rho[static_cast<size_t>(i)] = reflection_albedo(p, c, 16);
    total += rho[static_cast<size_t>(i)];
    if (spec) specular += reflection_albedo(*spec, c, 16);
    g_mean += table.g(c);
  }
  const Rgb t = total.to_rgb(1.0 / kNodes), s = specular.to_rgb(1.0 / kNodes);
  g_mean /= kNodes;
  for (int ch = 0; ch < 3; ++ch) {
    fit.kd[ch] = std::max(0.0f, t[ch] - s[ch]);
    fit.ks[ch] = g_mean > 0 ? std::max(0.0f, s[ch] / static_cast<float>(g_mean)) : 0.0f;
    const float sum = fit.kd[ch] + fit.ks[ch];
    if (sum > 1.0f) {
      fit.kd[ch] /= sum;
      fit.ks[ch] /= sum;
    }
  }
  for (int i = 0; i < kNodes; ++i) {
    const Rgb model = fit.kd + fit.ks * table.g(cosines[static_cast<size_t>(i)]);
    fit.albedo_error = std::max(fit.albedo_error, std::abs(luminance(model) - luminance(rho[static_cast<size_t>(i)])));
  }
  fit_albedo_table(p, fit);
  return fit;
}

namespace {
// A material's solver albedo at node k: its table's, or the Phong's own kd + ks g_n.
Rgb solver_albedo_at(const Material& m, const GlossyTable* table, int k) {
  if (!m.solver_albedo.empty()) return m.solver_albedo[static_cast<size_t>(k)];
  return table ? m.kd + m.ks * table->g(solver_albedo_node(k)) : m.kd;
}

// The mixture's table w a + (1 - w) c (empty if neither part has one: the mix is then a Phong's).
std::vector<Rgb> mixed_albedo(const Material& a, const Material& c, float w) {
  if (a.solver_albedo.empty() && c.solver_albedo.empty()) return {};
  const std::optional<GlossyTable> ta = a.is_glossy() ? std::optional<GlossyTable>(a.exponent) : std::nullopt;
  const std::optional<GlossyTable> tc = c.is_glossy() ? std::optional<GlossyTable>(c.exponent) : std::nullopt;
  std::vector<Rgb> mix(kSolverAlbedoNodes);
  for (int k = 0; k < kSolverAlbedoNodes; ++k)
    mix[static_cast<size_t>(k)] =
        solver_albedo_at(a, ta ? &*ta : nullptr, k) * w + solver_albedo_at(c, tc ? &*tc : nullptr, k) * (1.0f - w);
  return mix;
}
}  // namespace

void fit_exact_materials(std::vector<Material>& materials) {
  for (Material& m : materials) apply_phong_fit(m);
  for (Material& m : materials) {
    const BsdfParams& b = m.bsdf;
    if (b.type != BsdfType::mixture || b.mix_a >= materials.size() || b.mix_b >= materials.size()) continue;
    const Material &a = materials[b.mix_a], &c = materials[b.mix_b];
    const float w = std::clamp(b.mix_weight, 0.0f, 1.0f);
    m.kd = a.kd * w + c.kd * (1.0f - w);
    m.ks = a.ks * w + c.ks * (1.0f - w);
    m.exponent = luminance(a.ks) * w >= luminance(c.ks) * (1.0f - w) ? a.exponent : c.exponent;
    m.solver_albedo = mixed_albedo(a, c, w);
  }
}

void apply_phong_fit(Material& m) {
  if (m.bsdf.type == BsdfType::phong || m.bsdf.type == BsdfType::mixture) return;
  const PhongFit fit = fit_phong(m.bsdf);
  m.kd = fit.kd;
  m.ks = fit.ks;
  m.exponent = fit.exponent;
  m.solver_albedo = fit.albedo;
}

}  // namespace metrolux
