#pragma once
// Direct illumination at a surface point (docs/DESIGN.md §8.1): reflected radiance toward
// wo of the light that arrives straight from the emitters, with the true BRDF. Two techniques
// combined by the power heuristic (Veach 1997, §9.2):
//   emitter sampling: y ~ EmitterSampler, shadow ray x -> y, pdf_w = pdf_a * r^2 / cos_y;
//   BRDF sampling:    wi ~ Brdfs::sample, ray cast; if it lands on an emitting side, that side's
//                     Le, with the emitter technique's pdf_w of the same point for the weight.
// Emission of x itself (a camera ray that hits an emitter) is not included: that is the caller's.
#include "metrolux/raycast/raycaster.h"
#include "metrolux/render/emitters.h"
#include "metrolux/render/surface_point.h"

namespace metrolux {

enum class DirectStrategy {
  mis,           // both techniques, power heuristic (the default; lowest variance)
  emitter_only,  // emitter sampling with weight 1 (for tests)
  brdf_only,     // BRDF sampling with weight 1 (for tests)
};

// Mean over `samples` (>= 1) pairs of techniques of the direct reflected radiance at x toward
// wo_world (unit, pointing away from the surface to the viewer). 0 if wo is below x's side or the
// scene has no emitter. Each sample draws a fixed count of random numbers per technique.
Rgb estimate_direct(const World& world, const EmitterSampler& emitters, const SurfacePoint& x,
                    Vec3 wo_world, Rng& rng, int samples = 1,
                    DirectStrategy strategy = DirectStrategy::mis);

// --- The pieces, for the path tracer's next-event estimation ------------------------------

// One emitter-sampling contribution f * Le * cos_x / pdf_w, times the power-heuristic weight
// against BRDF sampling if `mis` (else weight 1). 0 if the sample is occluded, behind x or
// behind the emitting side. Draws 4 numbers (u_select as a double) from rng.
Rgb emitter_sample_contribution(const World& world, const EmitterSampler& emitters,
                                const SurfacePoint& x, Vec3 wo_world, Rng& rng, bool mis);
// The same for the emitter point y given (drawn by emitters.sample from the caller's numbers).
Rgb emitter_sample_contribution(const World& world, const EmitterSampler& emitters, const SurfacePoint& x,
                                Vec3 wo_world, const EmitterSample& y, bool mis);

// Solid-angle density with which the emitter technique, from point `from`, produces the point
// hit by a ray leaving `from` (0 if that side does not emit). hit must be valid.
float emitter_pdf_w(const World& world, const EmitterSampler& emitters, Vec3 from, const Hit& hit);

}  // namespace metrolux
