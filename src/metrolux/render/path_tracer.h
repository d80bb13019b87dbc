#pragma once
// Reference unidirectional path tracer (--method path): the ground truth the Metropolis image is
// compared against (docs/DESIGN.md §9, §11.3). At every vertex, next-event estimation (one
// emitter sample with a shadow ray) plus one BRDF sample that both continues the path and, if it
// lands on an emitting side, adds that emission; the two are combined by the power heuristic
// (render/direct.h). Russian roulette from bounce rr_start_bounce on, survival probability
// min(0.95, max component of the path throughput).
//
// The same loop is the final gather of the image pass (render/gather.h): a PathStop, if given,
// is asked at every vertex the path reaches after the first whether the path ends there with a
// known reflected radiance (the patch solution's); the emission found there is still added (with
// its MIS weight) before, so direct light is never counted twice.
#include "metrolux/render/deferred.h"
#include "metrolux/render/direct.h"
#include "metrolux/render/emitters.h"
#include "metrolux/render/film.h"
#include "metrolux/scene/camera.h"

namespace metrolux {

// Where a path may end early with a known reflected radiance instead of scattering again.
class PathStop {
 public:
  virtual ~PathStop() = default;
  // y: the vertex the path reached along a ray of length `distance` from the previous vertex
  // (asked before its frames are built, so a stop costs no more), wo: unit, from y back along
  // that ray. Returns true and sets `reflected` (finite, >= 0) to the radiance y reflects toward
  // wo (all of it: direct and indirect, without y's emission) if the path should stop at y and
  // take it; false to let the path continue.
  virtual bool stop(const SurfaceHit& y, Vec3 wo, float distance, Rgb& reflected) const = 0;
};

struct PathTracerOptions {
  int max_depth = 64;       // maximum scattering events: 0 = emission only, 1 = direct light
  int rr_start_bounce = 3;  // Russian roulette applies after this many scattering events
  FilmOptions film;         // spp, seed, threads, filter, progress, cancel, time budget
};

class PathTracer {
 public:
  PathTracer(const World& world, const PathTracerOptions& options);

  const World& world() const { return *world_; }
  const EmitterSampler& emitters() const { return emitters_; }
  const PathTracerOptions& options() const { return options_; }

  // Unbiased estimate of the radiance arriving along ray (from what it hits toward ray.org),
  // including the emission of the first surface hit. ray.dir must be unit.
  Rgb radiance(const Ray& ray, Rng& rng) const;

  // Unbiased estimate of the radiance leaving x toward wo_world (unit, on x's side): x's own
  // emission if include_emission, plus all reflected light (direct + indirect). With `stop`,
  // the path may end at a later vertex with the reflected radiance that stop supplies (above);
  // the estimate is then unbiased for the radiance that stop's values stand for. With `direct`,
  // *direct is set to the part of the returned value that is light arriving at x straight from
  // an emitter (the emitter sample and the MIS-weighted emission the first BRDF sample finds),
  // without x's own emission: the same samples' direct/indirect split.
  Rgb outgoing_radiance(const SurfacePoint& x, Vec3 wo_world, Rng& rng, bool include_emission = true,
                        const PathStop* stop = nullptr, Rgb* direct = nullptr) const;

  // outgoing_radiance with its shadow rays left for later (render/deferred.h): traces the path
  // (its BRDF rays one by one, drawing from rng as outgoing_radiance does), queues its shadow
  // rays in `shadows` and appends its terms to `terms`, in outgoing_radiance's order (the terms
  // of its `direct` part marked). After shadows.cast, deferred_sum of the appended terms is
  // outgoing_radiance's value, bit for bit.
  void outgoing_terms(const SurfacePoint& x, Vec3 wo_world, Rng& rng, bool include_emission, const PathStop* stop,
                      ShadowWave& shadows, std::vector<DeferredTerm>& terms) const;

  // Renders the camera's image with options().film, in waves of camera samples (docs/DESIGN.md
  // §8.6): a block's primary rays cast together (coherent), then each sample's path in order,
  // then all their shadow rays together; the same image as sample by sample, bit for bit.
  FilmResult render(const Camera& camera) const;

 private:
  const World* world_;
  PathTracerOptions options_;
  EmitterSampler emitters_;
};

// Mean outgoing radiance of a patch side averaged over its area, for comparison with a patch
// radiosity solution: `samples` uniform points on the patch, each with a cosine-distributed
// direction wo on that side, each estimating outgoing_radiance (so for a diffuse patch it is the
// side's area-averaged radiance, for a glossy one its cosine-weighted mean over directions).
struct PatchEstimate {
  Rgb mean;
  Rgb std_error;  // per channel: sample standard deviation / sqrt(samples)
};
PatchEstimate estimate_patch_radiance(const PathTracer& tracer, size_t patch, bool front,
                                      int samples, Rng& rng, bool include_emission = true);

}  // namespace metrolux
