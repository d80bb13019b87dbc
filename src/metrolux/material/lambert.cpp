// Lambert: f = albedo / pi on the viewer's side; cosine-weighted sampling (pdf = cos / pi).
#include "metrolux/material/bsdf.h"
#include "metrolux/math/sampling.h"

namespace metrolux {

Rgb lambert_eval(const BsdfParams& p, bool, Vec3 wo, Vec3 wi) {
  return wo.z > 0 && wi.z > 0 ? p.albedo * kInvPi : Rgb{0.0f};
}

float lambert_pdf(const BsdfParams&, bool, Vec3 wo, Vec3 wi) { return wo.z > 0 ? cosine_hemisphere_pdf_w(wi.z) : 0.0f; }

bool lambert_sample(const BsdfParams& p, bool front, Vec3 wo, float, float u1, float u2, BsdfSample& out) {
  out.wi = sample_cosine_hemisphere(u1, u2);
  out.f = lambert_eval(p, front, wo, out.wi);
  out.pdf_w = lambert_pdf(p, front, wo, out.wi);
  return out.pdf_w > 0;
}

}  // namespace metrolux
