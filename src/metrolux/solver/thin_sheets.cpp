// The solver's rays through thin sheets (solver/thin_sheets.h).
#include "metrolux/solver/thin_sheets.h"

#include "metrolux/material/fresnel.h"

#include <cmath>

namespace metrolux {

bool through_thin_sheets(const World& world, const Ray& ray, Hit& hit, Rgb& transmittance, float& distance) {
  distance = hit.valid() ? hit.t : 0.0f;
  Ray next = ray;
  float travelled = 0;
  for (int k = 0; hit.valid() && passes_solver_rays(world, hit.prim); ++k) {
    if (k == kMaxSheetCrossings) {
      hit = Hit{};
      return false;
    }
    const BsdfParams& sheet = world.material(hit.prim).bsdf;
    const PatchGeometry& g = world.patch(hit.prim);
    const float c = std::abs(dot(ray.dir, g.normal));
    const float R = fresnel_dielectric(c, sheet.ior);
    const float R2 = R < 1.0f ? 2.0f * R / (1.0f + R) : 1.0f;
    transmittance = transmittance * sheet.transmittance * (1.0f - R2);
    travelled += hit.t;
    next.org = g.point(hit.b1, hit.b2);  // on the sheet, which the next segment skips
    next.skip = hit.prim;
    next.tnear = 0.0f;
    next.tfar = std::numeric_limits<float>::infinity();
    Hit h;
    if (!world.caster().intersect(next, h)) {
      hit = Hit{};
      return false;
    }
    hit = h;
    distance = travelled + hit.t;
  }
  return hit.valid();
}

}  // namespace metrolux
