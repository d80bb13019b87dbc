// Dielectric interface (Mitsuba's dielectric / roughdielectric, Tungsten's dielectric /
// rough_dielectric, pbrt-v4's DielectricBxDF): reflection and refraction with the unpolarised
// Fresnel factor F of the relative index eta = ior seen from the front, 1/ior from the back.
// Smooth (alpha < kMinMicrofacetAlpha): two delta lobes, reflection chosen with probability F,
// weights albedo (reflection) and transmittance / eta^2 (refraction, radiance transport). Rough
// (Walter et al. 2007 with GGX): with the generalised half vector m = normalize(wo + eta wi),
//   reflection   f = albedo F D G / (4 |wo.z wi.z|)
//   refraction   f = transmittance (1 - F) D G |wi.m| |wo.m| / (|wi.z| wo.z (wi.m + wo.m / eta)^2) / eta^2
// sampled by visible normals, the lobe chosen with probability F(wo.m).
#include "metrolux/material/bsdf.h"
#include "metrolux/material/fresnel.h"
#include "metrolux/material/microfacet.h"

#include <cmath>

namespace metrolux {
namespace {

inline float relative_eta(const BsdfParams& p, bool front) { return front ? p.ior : 1.0f / p.ior; }

// The micronormal of the pair (facing wo) and the checks every rough evaluation shares: false
// if (wo, wi) cannot come from one micronormal.
bool half_vector(Vec3 wo, Vec3 wi, float eta, Vec3& m) {
  const bool reflect = wi.z > 0;
  Vec3 h = reflect ? wo + wi : wo + wi * eta;
  const float len2 = dot(h, h);
  if (!(len2 > 0) || wi.z == 0) return false;
  h = h / std::sqrt(len2);
  if (h.z < 0) h = -h;
  if (!(dot(h, wo) > 0)) return false;
  if (reflect ? !(dot(h, wi) > 0) : !(dot(h, wi) < 0)) return false;
  m = h;
  return true;
}

// f and pdf of the rough interface together.
Rgb rough_eval_pdf(const BsdfParams& p, bool front, Vec3 wo, Vec3 wi, float* pdf_w) {
  *pdf_w = 0;
  const float eta = relative_eta(p, front);
  Vec3 m;
  if (!(wo.z > 0) || !half_vector(wo, wi, eta, m)) return Rgb{0.0f};
  const Ggx ggx{p.alpha};
  const float cos_om = dot(wo, m), cos_im = dot(wi, m);
  const float F = fresnel_dielectric(cos_om, eta);
  const float d = ggx.D(m), g = ggx.G(wo, wi), vis = ggx.visible_pdf(wo, m);
  if (wi.z > 0) {
    *pdf_w = vis / (4.0f * cos_om) * F;
    return p.albedo * (F * d * g / (4.0f * wo.z * wi.z));
  }
  const float denom = cos_im + cos_om / eta;
  const float denom2 = denom * denom;
  if (!(denom2 > 0)) return Rgb{0.0f};
  *pdf_w = vis * std::abs(cos_im) / denom2 * (1.0f - F);
  const float f = (1.0f - F) * d * g * std::abs(cos_im * cos_om) / (std::abs(wi.z) * wo.z * denom2);
  return p.transmittance * (f / (eta * eta));
}

}  // namespace

Rgb dielectric_eval(const BsdfParams& p, bool front, Vec3 wo, Vec3 wi) {
  if (p.alpha < kMinMicrofacetAlpha) return Rgb{0.0f};
  float pdf;
  return rough_eval_pdf(p, front, wo, wi, &pdf);
}

float dielectric_pdf(const BsdfParams& p, bool front, Vec3 wo, Vec3 wi) {
  if (p.alpha < kMinMicrofacetAlpha) return 0.0f;
  float pdf;
  rough_eval_pdf(p, front, wo, wi, &pdf);
  return pdf;
}

bool dielectric_sample(const BsdfParams& p, bool front, Vec3 wo, float u_select, float u1, float u2, BsdfSample& out) {
  const float eta = relative_eta(p, front);
  if (p.alpha < kMinMicrofacetAlpha) {
    float cos_t = 0;
    const float F = fresnel_dielectric(wo.z, eta, &cos_t);
    out.delta = true;
    if (u_select < F) {
      out.wi = Vec3{-wo.x, -wo.y, wo.z};
      out.pdf_w = F;
      out.f = p.albedo * (F / out.wi.z);
    } else {
      if (!refract(wo, Vec3{0, 0, 1}, eta, out.wi)) return false;
      out.pdf_w = 1.0f - F;
      out.f = p.transmittance * ((1.0f - F) / (eta * eta * std::abs(out.wi.z)));
    }
    return true;
  }
  const Vec3 m = Ggx{p.alpha}.sample_visible(wo, u1, u2);
  const float F = fresnel_dielectric(dot(wo, m), eta);
  if (u_select < F) {
    out.wi = normalize(reflect(wo, m));
    if (!(out.wi.z > 0)) return false;
  } else {
    if (!refract(wo, m, eta, out.wi) || !(out.wi.z < 0)) return false;
  }
  out.f = rough_eval_pdf(p, front, wo, out.wi, &out.pdf_w);
  return out.pdf_w > 0;
}

}  // namespace metrolux
