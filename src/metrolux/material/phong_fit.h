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
#include "metrolux/material/material.h"

#include <vector>

namespace metrolux {

struct PhongFit {
  Rgb kd{0.0f}, ks{0.0f};
  float exponent = 1.0f;
  // max over cos_i in [0, 1] of |Lum(kd + ks g_n(cos_i)) - Lum(rho(cos_i))|, rho the BSDF's
  // reflection albedo: the fit's error in directional albedo.
  float albedo_error = 0.0f;
};

// The fit of an exact model (not phong or mixture); deterministic (stratified quadrature of
// bsdf_sample, ~40k samples, ~2 ms).
PhongFit fit_phong(const BsdfParams& params);

// Reflection albedo rho(cos_i) = ∫_{wi.z > 0} f cos dwi of the model (deterministic quadrature).
Rgb reflection_albedo(const BsdfParams& params, float cos_i, int strata = 24);
// The albedo transmitted to the other side (radiance weights times eta^2, i.e. of energy).
Rgb transmission_albedo(const BsdfParams& params, float cos_i, int strata = 24);

// Sets material.kd/ks/exponent to fit_phong(material.bsdf) (nothing for phong materials and
// mixtures).
void apply_phong_fit(Material& material);
// apply_phong_fit to every material, then each mixture gets the mix of its two parts' fits
// (kd and ks mixed by the weight, the exponent of the part with the larger ks). What
// load_scene does with every scene (the loaders fill in only the exact materials).
void fit_exact_materials(std::vector<Material>& materials);

}  // namespace metrolux
