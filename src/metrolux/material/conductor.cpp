// Conductor (Mitsuba's conductor / roughconductor, Tungsten's conductor / rough_conductor): the
// exact Fresnel reflectance of a complex index eta + i k (material/conductors.h names the usual
// metals), times the tint albedo. alpha >= kMinMicrofacetAlpha: GGX microfacets,
//   f = albedo F(wo.h) D(h) G(wo, wi) / (4 wo.z wi.z),  sampled by visible normals;
// else the smooth limit, a mirror (delta lobe of weight albedo F(wo.z)).
#include "metrolux/material/bsdf.h"
#include "metrolux/material/fresnel.h"
#include "metrolux/material/microfacet.h"

namespace metrolux {

Rgb conductor_eval(const BsdfParams& p, bool, Vec3 wo, Vec3 wi) {
  if (p.alpha < kMinMicrofacetAlpha) return Rgb{0.0f};
  Vec3 h;
  const float lobe = ggx_reflection(p.alpha, wo, wi, nullptr, &h);
  if (!(lobe > 0)) return Rgb{0.0f};
  return p.albedo * fresnel_conductor(dot(wo, h), p.eta, p.k) * lobe;
}

float conductor_pdf(const BsdfParams& p, bool, Vec3 wo, Vec3 wi) {
  if (p.alpha < kMinMicrofacetAlpha) return 0.0f;
  float pdf = 0;
  ggx_reflection(p.alpha, wo, wi, &pdf, nullptr);
  return pdf;
}

bool conductor_sample(const BsdfParams& p, bool front, Vec3 wo, float, float u1, float u2, BsdfSample& out) {
  if (p.alpha < kMinMicrofacetAlpha) {
    out.wi = Vec3{-wo.x, -wo.y, wo.z};
    out.delta = true;
    out.pdf_w = 1.0f;
    out.f = p.albedo * fresnel_conductor(wo.z, p.eta, p.k) / out.wi.z;
    return true;
  }
  if (!ggx_sample_reflection(p.alpha, wo, u1, u2, out.wi)) return false;
  out.f = conductor_eval(p, front, wo, out.wi);
  out.pdf_w = conductor_pdf(p, front, wo, out.wi);
  return true;
}

}  // namespace metrolux
