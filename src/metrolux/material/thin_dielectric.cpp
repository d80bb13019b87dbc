// Thin dielectric sheet (window glass; Mitsuba's thindielectric, Tungsten's thinsheet without
// interference): two parallel smooth interfaces of index ior with the light's internal
// reflections summed, R' = R + T^2 R / (1 - R^2) = 2R / (1 + R) for the single-interface
// Fresnel R at the incidence angle, T' = 1 - R'. Transmission goes straight through (wi = -wo:
// no offset, no refraction, no 1/eta^2 since both sides are air), tinted by transmittance; the
// reflection by albedo. Both lobes are deltas; reflection is chosen with probability R'.
#include "metrolux/material/bsdf.h"
#include "metrolux/material/fresnel.h"

#include <cmath>

namespace metrolux {

Rgb thin_dielectric_eval(const BsdfParams&, bool, Vec3, Vec3) { return Rgb{0.0f}; }
float thin_dielectric_pdf(const BsdfParams&, bool, Vec3, Vec3) { return 0.0f; }

bool thin_dielectric_sample(const BsdfParams& p, bool, Vec3 wo, float u_select, float, float, BsdfSample& out) {
  const float R = fresnel_dielectric(wo.z, p.ior);
  const float R2 = R < 1.0f ? 2.0f * R / (1.0f + R) : 1.0f;
  out.delta = true;
  if (u_select < R2) {
    out.wi = Vec3{-wo.x, -wo.y, wo.z};
    out.pdf_w = R2;
    out.f = p.albedo * (R2 / out.wi.z);
  } else {
    out.wi = -wo;
    out.pdf_w = 1.0f - R2;
    out.f = p.transmittance * ((1.0f - R2) / std::abs(out.wi.z));
  }
  return true;
}

}  // namespace metrolux
