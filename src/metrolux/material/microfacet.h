#pragma once
// The isotropic GGX (Trowbridge-Reitz) microfacet distribution with the height-correlated Smith
// masking-shadowing term and sampling of the visible normals (Heitz 2014, 2018), in the local
// frame (z = macro normal). alpha is the GGX width (Tungsten's and Mitsuba's "roughness" for
// the ggx distribution; alpha = roughness^2 in glTF). Used by the rough conductor, the rough
// dielectric, the coated diffuse's coat and glTF's specular lobe.
#include "metrolux/math/vec.h"

namespace metrolux {

// Below this alpha a BSDF treats its microfacet interface as smooth (a delta lobe).
inline constexpr float kMinMicrofacetAlpha = 1e-3f;

struct Ggx {
  float alpha = 0.1f;
  // D(m): density of micronormals per unit projected area (∫ D(m) m.z dm = 1); 0 if m.z <= 0.
  float D(Vec3 m) const;
  // Smith Lambda(w) (tan form); G1 = 1 / (1 + Lambda).
  float lambda(Vec3 w) const;
  float G1(Vec3 w) const { return 1.0f / (1.0f + lambda(w)); }
  // Height-correlated masking-shadowing of the pair: 1 / (1 + Lambda(wo) + Lambda(wi)).
  float G(Vec3 wo, Vec3 wi) const { return 1.0f / (1.0f + lambda(wo) + lambda(wi)); }
  // Density of the visible normals seen from wo (wo.z > 0): G1(wo) max(0, wo.m) D(m) / wo.z,
  // which integrates to 1 over m.
  float visible_pdf(Vec3 wo, Vec3 m) const;
  // A micronormal drawn with density visible_pdf(wo, .) from (u1, u2) in [0,1)^2; wo.z > 0.
  // Returns a unit vector with m.z > 0.
  Vec3 sample_visible(Vec3 wo, float u1, float u2) const;
};

}  // namespace metrolux
