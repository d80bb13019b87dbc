#pragma once
// What the solver carries of an exact material (docs/DESIGN.md §2.4): a diffuse part kd and a
// modified-Phong lobe (ks, exponent) fitted to the BSDF's reflection, so that the patch state of
// the paper represents every material. The fit matches
//   kd       = the cosine-weighted hemispherical mean of the BSDF's diffuse reflection albedo,
//   ks       = that mean of its specular (microfacet or mirror) reflection albedo, divided by the
//              lobe's own mean of g_n (so both reflect the same energy in diffuse light),
//   exponent = 2 / alpha^2 - 2 (the Phong lobe whose width matches GGX's near the mirror
//              direction, Walter et al. 2007), clamped to [1, 1e4]; 1e4 for smooth interfaces,
// then kd + ks <= 1 per channel. Light a BSDF transmits is not in the fit (the solver passes it
// on only through specular transmitters; see §2.4).
// The Phong lobe's directional albedo falls like cos_i toward grazing (g_n(c) ~ c), a metal's or a
// coat's does not (Fresnel), so kd + ks g_n(cos_i) is wrong by up to 0.5 at a given incidence
// even where its mean over diffuse light is right. The fit therefore also keeps the exact
// reflection albedo rho(cos_k) at kSolverAlbedoNodes nodes (`albedo`): the solver reflects that
// much at every incidence, its lobe part max(0, rho - kd) shaped by the Phong lobe (material/brdf.h
// Brdfs::rho, docs/DESIGN.md §2.4 "The albedo per incidence").
#include "metrolux/material/material.h"

#include <vector>

namespace metrolux {

// The solver's albedo table: node k of kSolverAlbedoNodes is cos_k = (k / (kSolverAlbedoNodes - 1))^2
// (dense toward grazing, as GlossyTable's nodes), linearly interpolated in cos between nodes.
inline constexpr int kSolverAlbedoNodes = 16;
inline float solver_albedo_node(int k) {
  const float t = static_cast<float>(k) / static_cast<float>(kSolverAlbedoNodes - 1);
  return t * t;
}
// The table's value at cos_i (clamped to [0, 1]); `table` has kSolverAlbedoNodes entries.
Rgb interpolate_solver_albedo(const std::vector<Rgb>& table, float cos_i);

struct PhongFit {
  Rgb kd{0.0f}, ks{0.0f};
  float exponent = 1.0f;
  // max over cos_i in [0, 1] of |Lum(kd + ks g_n(cos_i)) - Lum(rho(cos_i))|, rho the BSDF's
  // reflection albedo: the error in directional albedo of the Phong fit alone.
  float albedo_error = 0.0f;
  // rho(cos_k) at the nodes (solver_albedo_node); empty for lambert (whose kd is exact).
  std::vector<Rgb> albedo;
  // The same maximum for the table interpolated between nodes (at the midpoints): the error
  // left in what the solver reflects.
  float table_error = 0.0f;
};

// The fit of an exact model (not phong or mixture); deterministic (stratified quadrature of
// bsdf_sample, ~40k samples, ~2 ms).
PhongFit fit_phong(const BsdfParams& params);

// Reflection albedo rho(cos_i) = ∫_{wi.z > 0} f cos dwi of the model (deterministic quadrature).
Rgb reflection_albedo(const BsdfParams& params, float cos_i, int strata = 24);
// The albedo transmitted to the other side (radiance weights times eta^2, i.e. of energy).
Rgb transmission_albedo(const BsdfParams& params, float cos_i, int strata = 24);

// Sets material.kd/ks/exponent/solver_albedo to fit_phong(material.bsdf) (nothing for phong
// materials and mixtures).
void apply_phong_fit(Material& material);
// apply_phong_fit to every material, then each mixture gets the mix of its two parts' fits
// (kd and ks mixed by the weight, the exponent of the part with the larger ks, the albedo tables
// mixed by the weight, a part without one counting kd + ks g_n of its own exponent). What
// load_scene does with every scene (the loaders fill in only the exact materials).
void fit_exact_materials(std::vector<Material>& materials);

}  // namespace metrolux
