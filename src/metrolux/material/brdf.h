#pragma once
// Diffuse + modified-Phong BRDF of a Material, in the local shading frame (z = surface normal of
// the side the light arrives on). Directions wi (toward the light) and wo (toward the viewer)
// both point away from the surface and are unit vectors; if either has z <= 0 the BRDF is 0.
//
//   f(wi, wo)  = kd/pi + ks * lobe(wi, wo),  lobe = (n+2)/(2 pi) * max(0, dot(reflect(wi), wo))^n
//   rho(wi)    = kd + ks * g_n(cos_i)                    directional albedo, <= kd + ks <= 1
//   Δf(wi, wo) = f - rho(wi)/pi = ks * (lobe - g_n(cos_i)/pi)      (kd cancels; docs/DESIGN.md §2.2)
//   Δa(wi)     = ∫ |Δf| cos dw = ks * h_n(cos_i)
//
// g_n and h_n depend only on the exponent and cos_i; GlossyTable holds them tabulated.
// For an exact material with a solver albedo table (Material::solver_albedo, material/phong_fit.h)
// the directional albedo is the exact one, rho_exact(cos_i) (the table, interpolated), and the
// lobe carries A(cos_i) = max(0, rho_exact(cos_i) - kd) per channel in place of ks g_n(cos_i),
// keeping its shape (docs/DESIGN.md §2.4 "The albedo per incidence"):
//   rho(wi) = rho_exact(cos_i),  Δf(wi, wo) = A(cos_i) (lobe - g_n/pi) / g_n,  Δa(wi) = A(cos_i) h_n / g_n
// (not reciprocal, which shooting does not need; ∫ Δf cos dw = 0 still). Where rho_exact < kd
// (a coat's base toward grazing) A is 0: that light is reflected, diffusely.
// All integrals ∫ ... dw are over the upper hemisphere H+ (wo.z > 0) in solid angle.
#include "metrolux/material/material.h"
#include "metrolux/math/vec.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace metrolux {

// The lobe's own functions of the exponent n.
// Returns (n+2)/(2pi) cos^n(alpha), alpha the angle between wo and reflect(wi, z); 0 if
// wi.z <= 0, wo.z <= 0 or cos(alpha) <= 0. Symmetric in (wi, wo) bit for bit. cos(alpha) is
// normalised by the lengths of wi and wo (float vectors are unit only to ~1e-7, and cos^n
// amplifies that by n), so the value is that of the normalised directions.
float phong_lobe(float exponent, Vec3 wi, Vec3 wo);

// g_n(cos_i) = ∫_{H+} lobe(wi, w) cos(theta) dw and
// h_n(cos_i) = ∫_{H+} |lobe(wi, w) - g_n(cos_i)/pi| cos(theta) dw, computed by deterministic
// quadrature in double precision (absolute error ~1e-5 for n in [0, 1e5], cos_i in [0, 1]).
// Method: in the lobe's frame around the mirror direction (mu = cos alpha) the phi integral of
// the horizon-clipped cosine is closed form, K(mu) = ∫ max(0, mu c + sqrt(1-mu^2) s cos phi) dphi;
// the part mu >= sin_i (lobe cone fully above the horizon) is analytic; the rest is a composite
// Gauss-Legendre rule in t = mu^(n+1). h uses ∫ (lobe - g/pi) cos dw = 0: h = 2 ∫_{lobe > g/pi}.
// cos_i is clamped to [0, 1]. This is what GlossyTable tabulates.
struct GlossyAlbedo {
  double g = 0, h = 0;
};
GlossyAlbedo glossy_albedo_quadrature(double exponent, double cos_i);

// Tables of g_n and h_n for one exponent, on `resolution` nodes cos_k = (k/(resolution-1))^2
// (dense near grazing, where g and h of a narrow lobe bend fastest), linearly interpolated in
// cos_i between nodes. Interpolation error <= 4e-4 absolute for resolution 64 and any n in
// [0, 1e5] (worst near cos_i = 1 for n ~ 1). Building costs ~0.1 ms.
// g(1) = 1 exactly for every n (the modified Phong lobe conserves energy at normal incidence);
// 0 <= g <= 1, h >= 0. Arguments outside [0, 1] are clamped.
class GlossyTable {
 public:
  explicit GlossyTable(float exponent, int resolution = 64);
  float exponent() const { return exponent_; }
  int resolution() const { return static_cast<int>(g_.size()); }
  float g(float cos_i) const { return interpolate(g_, cos_i); }  // glossy directional albedo per unit ks
  float h(float cos_i) const { return interpolate(h_, cos_i); }  // albedo of |lobe - g/pi| per unit ks
 private:
  // Inline: the mapping looks g or h up two or three times per ray.
  float interpolate(const std::vector<float>& values, float cos_i) const {
    const float c = std::clamp(cos_i, 0.0f, 1.0f);
    const int last = static_cast<int>(values.size()) - 1;
    int k = std::min(static_cast<int>(std::sqrt(c) * static_cast<float>(last)), last - 1);
    // sqrt rounding can put c just outside [c_k, c_k+1]; step to the right interval.
    if (k > 0 && c < nodes_[k]) --k;
    if (k < last - 1 && c > nodes_[k + 1]) ++k;
    const float c0 = nodes_[k], c1 = nodes_[k + 1];
    const float w = std::clamp((c - c0) / (c1 - c0), 0.0f, 1.0f);
    return std::lerp(values[k], values[k + 1], w);  // exact at the nodes (g(1) == 1)
  }
  float exponent_;
  std::vector<float> g_, h_;
  std::vector<float> nodes_;  // the nodes cos_k = (k/(resolution-1))^2, in float
};

// Per-scene BRDF evaluator: one GlossyTable per distinct exponent of glossy materials.
// Move-only. Material ids are not range-checked (hot path).
// The exact parameters b at a point of tint t: albedo ⊙ t.kd, and for a dielectric or thin sheet
// its transmittance ⊙ t.kd too (b itself if t.kd is 1).
BsdfParams tinted_params(const BsdfParams& b, const AlbedoTint& t);

class Brdfs {
 public:
  explicit Brdfs(const std::vector<Material>& materials);
  const Material& material(uint32_t id) const { return materials_[id]; }
  uint32_t size() const { return static_cast<uint32_t>(materials_.size()); }
  // The table of a glossy material's exponent, or nullptr if the material is not glossy.
  const GlossyTable* table(uint32_t mat) const {
    const int t = table_of_[mat];
    return t < 0 ? nullptr : tables_[t].get();
  }
  size_t table_count() const { return tables_.size(); }

  // kd/pi + ks lobe(wi, wo); 0 if wi.z <= 0 or wo.z <= 0.
  Rgb f(uint32_t mat, Vec3 wi, Vec3 wo) const;
  // The solver's reflection (the header's first lines; with a solver albedo table, its A in place
  // of ks g_n):
  // kd + ks g_n(cos_i); 0 if cos_i <= 0.
  Rgb rho(uint32_t mat, float cos_i) const;
  // ks (lobe(wi, wo) - g_n(cos_i)/pi) = f - rho/pi; 0 if wi.z <= 0 or wo.z <= 0, and 0 for
  // non-glossy materials.
  Rgb delta_f(uint32_t mat, Vec3 wi, Vec3 wo) const;
  // ks h_n(cos_i) = ∫ |delta_f| cos dw; 0 if cos_i <= 0 or the material is not glossy.
  Rgb delta_a(uint32_t mat, float cos_i) const;
  // Whether the solver's reflection of the material follows its albedo table.
  bool has_solver_albedo(uint32_t mat) const { return !albedo_[mat].empty(); }

  // Probability that sample() picks the glossy lobe: Lum(ks g(cos_i)) / (Lum(kd) + Lum(ks g));
  // 0 if the material is not glossy, if cos_i <= 0 or if the BRDF is black.
  float glossy_probability(uint32_t mat, float cos_i) const;

  // Samples wo given wi: picks glossy if u_select < glossy_probability(wi.z), else diffuse; then
  // lobe sampling around reflect(wi) (sample_phong_lobe) or cosine sampling, with (u1, u2).
  // Returns false if no direction could be made (wi.z <= 0, black BRDF, or a lobe sample below
  // the horizon: then wo.z <= 0, pdf_w = 0, f = 0 and the caller treats the path as absorbed).
  // On success, out.f = f(mat, wi, wo) (the full BRDF, both parts) and out.pdf_w =
  // pdf(mat, wi, wo) > 0 (the mixture density of wo per solid angle). The mixture density
  // integrates over H+ to the probability of success, 1 - P(glossy) P(lobe sample below horizon).
  // u_select, u1, u2 in [0, 1).
  struct Sample {
    Vec3 wo;
    float pdf_w = 0;
    Rgb f;
  };
  bool sample(uint32_t mat, Vec3 wi, float u_select, float u1, float u2, Sample& out) const;
  // (1 - P) wo.z/pi + P phong_lobe_pdf_w(n, reflect(wi), wo), P = glossy_probability(wi.z);
  // 0 if wi.z <= 0 or wo.z <= 0.
  float pdf(uint32_t mat, Vec3 wi, Vec3 wo) const;
  // f(mat, wi, wo) and pdf(mat, wo, wi) (the density of sampling wi given wo) from one lobe
  // evaluation and one lookup of P: the same bits as the two calls (the lobe is symmetric bit
  // for bit). 0 and *pdf_w = 0 if wi.z <= 0 or wo.z <= 0.
  Rgb f_and_pdf(uint32_t mat, Vec3 wi, Vec3 wo, float* pdf_w) const;

  // --- The exact material (material/bsdf.h's conventions: local frame on the viewer's side,
  // wo toward the viewer, wi toward the light, wi.z < 0 transmission; `front` the viewer's side),
  // at a point whose textures give `tint` (AlbedoTint: 1 where untextured).
  // For phong materials these are f, pdf(mat, wo, wi) and sample(mat, wo, ...) above (the same
  // bits when the tint is 1) with kd ⊙ tint.kd and ks ⊙ tint.ks; mixtures combine their two
  // materials under the same tint; every other type is bsdf_eval & co. of tinted_params.
  // Non-delta part of the BSDF.
  Rgb eval(uint32_t mat, bool front, Vec3 wo, Vec3 wi, const AlbedoTint& tint = {}) const;
  // Solid-angle density of wi under sample_bsdf (non-delta lobes).
  float density(uint32_t mat, bool front, Vec3 wo, Vec3 wi, const AlbedoTint& tint = {}) const;
  // eval and density together.
  Rgb eval_density(uint32_t mat, bool front, Vec3 wo, Vec3 wi, float* pdf_w, const AlbedoTint& tint = {}) const;
  // A sample of wi (BsdfSample: delta lobes flagged).
  bool sample_bsdf(uint32_t mat, bool front, Vec3 wo, float u_select, float u1, float u2, BsdfSample& out,
                   const AlbedoTint& tint = {}) const;
  // The material (or a part of a mixture) sends light to the other side.
  bool transmits(uint32_t mat) const { return transmits_[mat] != 0; }

 private:
  std::vector<Material> materials_;
  std::vector<int> table_of_;  // material -> index into tables_ (-1: not glossy)
  std::vector<std::unique_ptr<GlossyTable>> tables_;
  std::vector<uint8_t> transmits_;
  // Per material: its solver albedo table (Material::solver_albedo) if it is glossy and has
  // one, else empty.
  std::vector<std::vector<Rgb>> albedo_;
  // A(cos_i) = max(0, rho_exact(cos_i) - kd) of a material with a table.
  Rgb lobe_albedo(uint32_t mat, float cos_i) const;
};

// Samples the Phong lobe around the unit axis: cos(alpha) = u1^(1/(n+1)), phi = 2 pi u2 (computed
// through expm1/log so that narrow lobes keep their precision). Density over the whole sphere:
// phong_lobe_pdf_w(n, axis, w) = (n+1)/(2pi) max(0, dot(axis, w))^n. Samples below the surface
// horizon are the caller's concern. u in [0,1)^2. Returns a unit vector. The density, like
// phong_lobe, normalises axis and w before taking the cosine.
Vec3 sample_phong_lobe(float exponent, Vec3 axis, float u1, float u2);
float phong_lobe_pdf_w(float exponent, Vec3 axis, Vec3 w);

// x^n for x in [0, 1] and n >= 0, in double: by repeated squaring (times sqrt(x) for a half
// integer) when 2n is an integer up to 32768, else std::pow. Relative error <= ~2n ulp of double
// (4e-12 at n = 1e4) against the exact power, so the same float lobe values as std::pow but for a
// last-bit rounding now and then; the Phong lobe's exponents are mostly such numbers (the
// staircase's 48, 198 and 1e4 too), and std::pow was the lobe's whole cost (2.5-3x the squaring).
double lobe_power(double x, double n);

// Mirror direction of wi about the local normal (0, 0, 1).
constexpr Vec3 reflect_local(Vec3 wi) { return {-wi.x, -wi.y, wi.z}; }

}  // namespace metrolux
