// Dispatch of the BSDF models on their type, and what the microfacet models share
// (material/bsdf.h).
#include "metrolux/material/bsdf.h"

#include "metrolux/material/fresnel.h"
#include "metrolux/material/microfacet.h"

namespace metrolux {

const char* bsdf_type_name(BsdfType type) {
  switch (type) {
    case BsdfType::phong:
      return "phong";
    case BsdfType::lambert:
      return "lambert";
    case BsdfType::conductor:
      return "conductor";
    case BsdfType::dielectric:
      return "dielectric";
    case BsdfType::thin_dielectric:
      return "thin_dielectric";
    case BsdfType::coated_diffuse:
      return "coated_diffuse";
    case BsdfType::gltf_pbr:
      return "gltf_pbr";
    case BsdfType::mixture:
      return "mixture";
  }
  return "?";
}

void prepare_bsdf(BsdfParams& p) {
  if (p.type == BsdfType::coated_diffuse)
    p.coat_internal = static_cast<float>(diffuse_fresnel(1.0 / static_cast<double>(p.ior)));
}

Rgb bsdf_eval(const BsdfParams& p, bool front, Vec3 wo, Vec3 wi) {
  switch (p.type) {
    case BsdfType::lambert:
      return lambert_eval(p, front, wo, wi);
    case BsdfType::conductor:
      return conductor_eval(p, front, wo, wi);
    case BsdfType::dielectric:
      return dielectric_eval(p, front, wo, wi);
    case BsdfType::thin_dielectric:
      return thin_dielectric_eval(p, front, wo, wi);
    case BsdfType::coated_diffuse:
      return coated_diffuse_eval(p, front, wo, wi);
    case BsdfType::gltf_pbr:
      return gltf_pbr_eval(p, front, wo, wi);
    default:
      return Rgb{0.0f};
  }
}

float bsdf_pdf(const BsdfParams& p, bool front, Vec3 wo, Vec3 wi) {
  switch (p.type) {
    case BsdfType::lambert:
      return lambert_pdf(p, front, wo, wi);
    case BsdfType::conductor:
      return conductor_pdf(p, front, wo, wi);
    case BsdfType::dielectric:
      return dielectric_pdf(p, front, wo, wi);
    case BsdfType::thin_dielectric:
      return thin_dielectric_pdf(p, front, wo, wi);
    case BsdfType::coated_diffuse:
      return coated_diffuse_pdf(p, front, wo, wi);
    case BsdfType::gltf_pbr:
      return gltf_pbr_pdf(p, front, wo, wi);
    default:
      return 0.0f;
  }
}

bool bsdf_sample(const BsdfParams& p, bool front, Vec3 wo, float u_select, float u1, float u2, BsdfSample& out) {
  out = BsdfSample{};
  if (!(wo.z > 0)) return false;
  bool ok = false;
  switch (p.type) {
    case BsdfType::lambert:
      ok = lambert_sample(p, front, wo, u_select, u1, u2, out);
      break;
    case BsdfType::conductor:
      ok = conductor_sample(p, front, wo, u_select, u1, u2, out);
      break;
    case BsdfType::dielectric:
      ok = dielectric_sample(p, front, wo, u_select, u1, u2, out);
      break;
    case BsdfType::thin_dielectric:
      ok = thin_dielectric_sample(p, front, wo, u_select, u1, u2, out);
      break;
    case BsdfType::coated_diffuse:
      ok = coated_diffuse_sample(p, front, wo, u_select, u1, u2, out);
      break;
    case BsdfType::gltf_pbr:
      ok = gltf_pbr_sample(p, front, wo, u_select, u1, u2, out);
      break;
    default:
      ok = false;
  }
  if (!ok || !(out.pdf_w > 0) || !std::isfinite(out.pdf_w) || out.wi.z == 0 || !is_finite(out.f)) {
    out = BsdfSample{};
    return false;
  }
  return true;
}

bool bsdf_transmits(const BsdfParams& p) {
  return p.type == BsdfType::dielectric || p.type == BsdfType::thin_dielectric ||
         (p.type == BsdfType::gltf_pbr && p.transmission > 0 && p.metallic < 1);
}

bool bsdf_is_delta(const BsdfParams& p) {
  const bool smooth = p.alpha < kMinMicrofacetAlpha;
  return p.type == BsdfType::thin_dielectric ||
         (smooth && (p.type == BsdfType::conductor || p.type == BsdfType::dielectric));
}

float ggx_reflection(float alpha, Vec3 wo, Vec3 wi, float* pdf_w, Vec3* h_out) {
  if (pdf_w) *pdf_w = 0;
  if (!(wo.z > 0) || !(wi.z > 0)) return 0.0f;
  const Vec3 sum = wo + wi;
  const float len2 = dot(sum, sum);
  if (!(len2 > 0)) return 0.0f;
  const Vec3 h = sum / std::sqrt(len2);
  if (h_out) *h_out = h;
  const Ggx ggx{alpha};
  const float d = ggx.D(h);
  const float c = dot(wo, h);
  if (!(c > 0)) return 0.0f;
  if (pdf_w) *pdf_w = ggx.visible_pdf(wo, h) / (4.0f * c);
  return d * ggx.G(wo, wi) / (4.0f * wo.z * wi.z);
}

bool ggx_sample_reflection(float alpha, Vec3 wo, float u1, float u2, Vec3& wi) {
  const Vec3 h = Ggx{alpha}.sample_visible(wo, u1, u2);
  wi = normalize(reflect(wo, h));
  return wi.z > 0;
}

}  // namespace metrolux
