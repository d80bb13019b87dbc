// Coated diffuse (Tungsten's plastic / rough_plastic, Mitsuba's plastic / roughplastic): a
// diffuse base of albedo a under a dielectric coat of index ior. The coat reflects with
// Fresnel F (GGX microfacets of width alpha, or a mirror when smooth); the light it transmits
// reaches the base, is re-reflected between base and coat (the coat's internal diffuse
// reflectance F_in = diffuse_fresnel(1/ior), a geometric series), and leaves through it:
//   f = F D G / (4 wo.z wi.z)                                        (coat; delta if smooth)
//     + (1 - F(wi.z)) (1 - F(wo.z)) / ior^2 * a / (1 - a F_in) / pi * exp(-s (1/wi.z + 1/wo.z))
// with s = sigma_a * thickness. With a = 1, s = 0 and a smooth coat no energy is lost: the
// directional albedo is F + (1 - F) = 1 (since (1 - diffuse_fresnel(ior)) = ior^2 (1 - F_in)).
// The coat is sampled with probability F(wo.z) / (F(wo.z) + (1 - F(wo.z)) Lum(a)), the base
// cosine-weighted.
#include "metrolux/material/bsdf.h"
#include "metrolux/material/fresnel.h"
#include "metrolux/material/microfacet.h"
#include "metrolux/math/sampling.h"

#include <cmath>

namespace metrolux {
namespace {

inline bool smooth(const BsdfParams& p) { return p.alpha < kMinMicrofacetAlpha; }

float coat_probability(const BsdfParams& p, float cos_o) {
  const float F = fresnel_dielectric(cos_o, p.ior);
  const float base = (1.0f - F) * std::clamp(luminance(p.albedo), 0.0f, 1.0f);
  return F + base > 0 ? F / (F + base) : 1.0f;
}

Rgb base_eval(const BsdfParams& p, Vec3 wo, Vec3 wi) {
  if (!(wo.z > 0) || !(wi.z > 0)) return Rgb{0.0f};
  const float Fo = fresnel_dielectric(wo.z, p.ior), Fi = fresnel_dielectric(wi.z, p.ior);
  const float internal = p.coat_internal >= 0 ? p.coat_internal : static_cast<float>(diffuse_fresnel(1.0 / p.ior));
  Rgb a = p.albedo;
  for (int c = 0; c < 3; ++c) a[c] = std::clamp(a[c], 0.0f, 1.0f) / (1.0f - std::clamp(a[c], 0.0f, 1.0f) * internal);
  Rgb v = a * ((1.0f - Fi) * (1.0f - Fo) / (p.ior * p.ior) * kInvPi);
  if (max_component(p.coat_absorption) > 0) {
    const float path = 1.0f / wi.z + 1.0f / wo.z;
    for (int c = 0; c < 3; ++c) v[c] *= std::exp(-p.coat_absorption[c] * path);
  }
  return v;
}

Rgb coat_eval(const BsdfParams& p, Vec3 wo, Vec3 wi, float* pdf_w) {
  Vec3 h;
  const float lobe = ggx_reflection(p.alpha, wo, wi, pdf_w, &h);
  if (!(lobe > 0)) return Rgb{0.0f};
  return Rgb(fresnel_dielectric(dot(wo, h), p.ior) * lobe);
}

}  // namespace

Rgb coated_diffuse_eval(const BsdfParams& p, bool, Vec3 wo, Vec3 wi) {
  Rgb f = base_eval(p, wo, wi);
  if (!smooth(p)) f += coat_eval(p, wo, wi, nullptr);
  return f;
}

float coated_diffuse_pdf(const BsdfParams& p, bool, Vec3 wo, Vec3 wi) {
  if (!(wo.z > 0) || !(wi.z > 0)) return 0.0f;
  const float pc = coat_probability(p, wo.z);
  float pdf = (1.0f - pc) * cosine_hemisphere_pdf_w(wi.z);
  if (!smooth(p)) {
    float coat_pdf = 0;
    coat_eval(p, wo, wi, &coat_pdf);
    pdf += pc * coat_pdf;
  }
  return pdf;
}

bool coated_diffuse_sample(const BsdfParams& p, bool front, Vec3 wo, float u_select, float u1, float u2,
                           BsdfSample& out) {
  const float pc = coat_probability(p, wo.z);
  if (u_select < pc) {
    if (smooth(p)) {
      out.wi = Vec3{-wo.x, -wo.y, wo.z};
      out.delta = true;
      out.pdf_w = pc;
      out.f = Rgb(fresnel_dielectric(wo.z, p.ior) / out.wi.z);
      return true;
    }
    if (!ggx_sample_reflection(p.alpha, wo, u1, u2, out.wi)) return false;
  } else {
    out.wi = sample_cosine_hemisphere(u1, u2);
  }
  out.f = coated_diffuse_eval(p, front, wo, out.wi);
  out.pdf_w = coated_diffuse_pdf(p, front, wo, out.wi);
  return out.pdf_w > 0;
}

}  // namespace metrolux
