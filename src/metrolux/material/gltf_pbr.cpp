// glTF 2.0 metallic-roughness (the specification's appendix B BRDF), with
// KHR_materials_transmission (thin-walled: no volume extension) and KHR_materials_ior:
//   f = metallic * F_m spec + (1 - metallic) * [F_d spec + (1 - F_d) tr base spec~ + (1 - tr) base / pi c_d]
// spec = the GGX lobe D G / (4 wo.z wi.z) of width alpha (= roughness^2), F_m = Schlick with
// f0 = base colour, F_d = Schlick with f0 = ((ior - 1)/(ior + 1))^2, both at the half vector
// of (wo, wi); spec~ = the same lobe mirrored through the surface plane (thin-walled
// transmission: light passes the sheet without refraction). The diffuse base is weighted by
//   c_d = (1 - S(wo.z)) (1 - S(wi.z)) / (1 - S_avg),  S = Schlick of f0 at the macro normal,
//   S_avg = f0 + (1 - f0)/21 its cosine-weighted mean,
// instead of the specification's (1 - F_d(h)): reciprocal, and its albedo is exactly
// 1 - S(wo.z), so the material never reflects more than it receives (the specification's
// weighting gains up to 18% at grazing incidence; measured by the furnace test). Smooth
// (alpha < kMinMicrofacetAlpha): spec and spec~ are delta lobes (F at wo.z). Lobes chosen by
// their estimated weights at wo.
#include "metrolux/material/bsdf.h"
#include "metrolux/material/fresnel.h"
#include "metrolux/material/microfacet.h"
#include "metrolux/math/sampling.h"

#include <cmath>

namespace metrolux {
namespace {

inline bool smooth(const BsdfParams& p) { return p.alpha < kMinMicrofacetAlpha; }
inline float dielectric_f0(const BsdfParams& p) {
  const float r = (p.ior - 1.0f) / (p.ior + 1.0f);
  return r * r;
}
inline Vec3 mirror_z(Vec3 w) { return {w.x, w.y, -w.z}; }

// Selection probabilities of (specular reflection, diffuse, transmission) at wo.
struct Lobes {
  float spec = 0, diffuse = 0, trans = 0;
};
Lobes lobe_probabilities(const BsdfParams& p, float cos_o) {
  const float m = std::clamp(p.metallic, 0.0f, 1.0f), tr = std::clamp(p.transmission, 0.0f, 1.0f);
  const float Fd = fresnel_schlick(Rgb(dielectric_f0(p)), cos_o).r;
  const float base = std::clamp(luminance(p.albedo), 0.0f, 1.0f);
  Lobes l;
  l.spec = m * luminance(fresnel_schlick(p.albedo, cos_o)) + (1.0f - m) * Fd;
  l.diffuse = (1.0f - m) * (1.0f - Fd) * (1.0f - tr) * base;
  l.trans = (1.0f - m) * (1.0f - Fd) * tr * base;
  const float sum = l.spec + l.diffuse + l.trans;
  if (!(sum > 0)) return Lobes{1.0f, 0.0f, 0.0f};
  l.spec /= sum;
  l.diffuse /= sum;
  l.trans /= sum;
  return l;
}

// The specular reflectance (metal and dielectric Fresnel mixed) at cosine c.
Rgb specular_fresnel(const BsdfParams& p, float c) {
  const float m = std::clamp(p.metallic, 0.0f, 1.0f);
  return fresnel_schlick(p.albedo, c) * m + fresnel_schlick(Rgb(dielectric_f0(p)), c) * (1.0f - m);
}

Rgb eval_pdf(const BsdfParams& p, Vec3 wo, Vec3 wi, float* pdf_w) {
  *pdf_w = 0;
  if (!(wo.z > 0) || wi.z == 0) return Rgb{0.0f};
  const float m = std::clamp(p.metallic, 0.0f, 1.0f), tr = std::clamp(p.transmission, 0.0f, 1.0f);
  const Lobes l = lobe_probabilities(p, wo.z);
  const float f0 = dielectric_f0(p);
  if (wi.z > 0) {
    const Vec3 h = normalize(wo + wi);
    const float c = std::max(0.0f, dot(wo, h));
    const float so = fresnel_schlick(Rgb(f0), wo.z).r, si = fresnel_schlick(Rgb(f0), wi.z).r;
    const float s_avg = f0 + (1.0f - f0) / 21.0f;
    Rgb f = p.albedo * ((1.0f - m) * (1.0f - so) * (1.0f - si) / (1.0f - s_avg) * (1.0f - tr) * kInvPi);
    *pdf_w = l.diffuse * cosine_hemisphere_pdf_w(wi.z);
    if (!smooth(p)) {
      float spec_pdf = 0;
      const float lobe = ggx_reflection(p.alpha, wo, wi, &spec_pdf, nullptr);
      f += specular_fresnel(p, c) * lobe;
      *pdf_w += l.spec * spec_pdf;
    }
    return f;
  }
  if (smooth(p) || tr <= 0) return Rgb{0.0f};
  const Vec3 wr = mirror_z(wi);
  float spec_pdf = 0;
  Vec3 h;
  const float lobe = ggx_reflection(p.alpha, wo, wr, &spec_pdf, &h);
  const float Fd = fresnel_schlick(Rgb(f0), std::max(0.0f, dot(wo, h))).r;
  *pdf_w = l.trans * spec_pdf;
  return p.albedo * ((1.0f - m) * tr * (1.0f - Fd) * lobe);
}

}  // namespace

Rgb gltf_pbr_eval(const BsdfParams& p, bool, Vec3 wo, Vec3 wi) {
  float pdf;
  return eval_pdf(p, wo, wi, &pdf);
}

float gltf_pbr_pdf(const BsdfParams& p, bool, Vec3 wo, Vec3 wi) {
  float pdf;
  eval_pdf(p, wo, wi, &pdf);
  return pdf;
}

bool gltf_pbr_sample(const BsdfParams& p, bool, Vec3 wo, float u_select, float u1, float u2, BsdfSample& out) {
  const Lobes l = lobe_probabilities(p, wo.z);
  const bool spec = u_select < l.spec;
  const bool trans = !spec && u_select >= l.spec + l.diffuse;
  if (smooth(p) && (spec || trans)) {
    const float m = std::clamp(p.metallic, 0.0f, 1.0f), tr = std::clamp(p.transmission, 0.0f, 1.0f);
    out.delta = true;
    if (spec) {
      out.wi = Vec3{-wo.x, -wo.y, wo.z};
      out.pdf_w = l.spec;
      out.f = specular_fresnel(p, wo.z) / wo.z;
    } else {
      const float Fd = fresnel_schlick(Rgb(dielectric_f0(p)), wo.z).r;
      out.wi = -wo;
      out.pdf_w = l.trans;
      out.f = p.albedo * ((1.0f - m) * tr * (1.0f - Fd) / wo.z);
    }
    return out.pdf_w > 0;
  }
  if (spec || trans) {
    if (!ggx_sample_reflection(p.alpha, wo, u1, u2, out.wi)) return false;
    if (trans) out.wi = mirror_z(out.wi);
  } else {
    out.wi = sample_cosine_hemisphere(u1, u2);
  }
  out.f = eval_pdf(p, wo, out.wi, &out.pdf_w);
  return out.pdf_w > 0;
}

}  // namespace metrolux
