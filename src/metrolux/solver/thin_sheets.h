#pragma once
// Thin sheets in the solver (docs/DESIGN.md §2.4): window glass (material/bsdf.h
// thin_dielectric) transmits straight through, without offset, so a transfer from a source
// point y to a receiver x through a pane stays on the straight line y -> x. The solver's rays
// therefore pass every sheet, and the transfer carries the sheets' transmittance as a factor of
// its visibility: every mapping of the solver (the basic method, the receiver-first
// connections, the gathering rays) sees the same straight transfers, so their densities and MIS
// weights are unchanged. The sheets themselves neither receive nor shoot in the solution
// (their Fresnel reflection, 8% at normal incidence, is not in it); per pixel they are exact.
#include "metrolux/raycast/raycaster.h"
#include "metrolux/world/world.h"

namespace metrolux {

inline constexpr int kMaxSheetCrossings = 16;

// Whether `patch`'s material is a thin sheet the solver's rays pass.
inline bool passes_solver_rays(const World& world, size_t patch) {
  return world.material(patch).bsdf.type == BsdfType::thin_dielectric;
}

// For `hit`, the hit of `ray` (unit direction), on a thin sheet: casts on from the hit point
// along the same line (the sheet's triangle skipped) until a hit that is not a sheet, which
// replaces `hit`, multiplying `transmittance` per channel by each crossed sheet's
// tint * (1 - R'), R' = 2R/(1+R) at the crossing's cosine (material/thin_dielectric.cpp).
// `distance` receives the length along the line from ray.org to the final hit. Returns false
// (hit invalid) if the line leaves the scene or crosses more than kMaxSheetCrossings sheets.
// A hit not on a sheet is left as it is (distance = hit.t).
bool through_thin_sheets(const World& world, const Ray& ray, Hit& hit, Rgb& transmittance, float& distance);

}  // namespace metrolux
