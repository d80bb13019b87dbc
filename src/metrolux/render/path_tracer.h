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
// its MIS weight) before, so direct light is never counted twice. A path that has crossed glass
// whose transmitted light the solution does not carry (solution_carries, render/surface_point.h)
// is never asked again: from there on it is the path tracer's.
#include "metrolux/render/deferred.h"
#include "metrolux/render/direct.h"
#include "metrolux/render/emitters.h"
#include "metrolux/render/film.h"
#include "metrolux/scene/camera.h"

#include <vector>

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

  // Renders the camera's image with options().film, in waves of camera samples (docs/DESIGN.md
  // §8.6): a block's primary rays cast together (coherent), then its paths breadth-first
  // (PathWave, each path with its own Rng seeded from the tile's in sample order), then all
  // their shadow rays together. Independent of the block size and the thread count.
  FilmResult render(const Camera& camera) const;

 private:
  const World* world_;
  PathTracerOptions options_;
  EmitterSampler emitters_;
};

// A path's own random numbers for the waves: an Rng seeded (seed and stream) from four numbers
// of `rng`, so that paths traced breadth-first draw as they would one after the other.
inline Rng path_stream(Rng& rng) {
  const uint64_t seed = (static_cast<uint64_t>(rng.next_u32()) << 32) | rng.next_u32();
  const uint64_t stream = (static_cast<uint64_t>(rng.next_u32()) << 32) | rng.next_u32();
  return Rng(seed, stream);
}

// Paths traced breadth-first (docs/DESIGN.md §8.6): PathTracer::outgoing_radiance of many
// starting points, each path drawing from its own Rng in the order outgoing_radiance does. add()
// queues a path; trace() takes every path queued since the last trace() one vertex at a time
// (their BRDF rays of one bounce in one stream; their shadow rays only queued); cast_shadows()
// casts all the wave's shadow rays in one stream; radiance(i) is then path i's
// outgoing_radiance, the same float operations in the same order (each path's terms are summed
// in its own order, render/deferred.h), so the same bits for the same random numbers.
class PathWave {
 public:
  // Empties the wave for paths of `tracer` with `stop` (keeps the buffers).
  void reset(const PathTracer& tracer, const PathStop* stop);
  // Queues outgoing_radiance(x, wo_world, *rng, include_emission, stop); *rng must live until
  // trace() and is drawn from only there. may_stop = false: the path never asks the stop (it
  // starts past glass the solution does not see through). Returns the path's index.
  size_t add(const SurfacePoint& x, Vec3 wo_world, Rng* rng, bool include_emission, bool may_stop = true);
  void trace();
  void cast_shadows();
  // Path i's outgoing_radiance (after cast_shadows), its direct part in *direct if given.
  Rgb radiance(size_t path, Rgb* direct = nullptr) const {
    if (direct) *direct = paths_[path].direct;
    return paths_[path].sum;
  }

 private:
  struct Path {
    SurfacePoint x;
    Vec3 wo;
    Rgb beta{1.0f};
    bool may_stop = true;  // false past glass the solution does not see through
    Rng* rng = nullptr;
    Rgb sum{0.0f}, direct{0.0f};  // after cast_shadows
    // The BRDF sample whose ray this bounce casts.
    BrdfSampleWorld s;
  };
  struct Term {
    DeferredTerm term;
    uint32_t path;
  };
  const PathTracer* tracer_ = nullptr;
  const PathStop* stop_ = nullptr;
  std::vector<Path> paths_;
  size_t traced_ = 0;                    // paths_[traced_..] wait for trace()
  std::vector<uint32_t> active_, next_;  // paths going on
  std::vector<Ray> rays_;
  std::vector<Hit> hits_;
  std::vector<Term> terms_;  // in the order they were added (each path's in its order)
  ShadowWave shadows_;
};

// Mean outgoing radiance of a patch side averaged over its area, for comparison with a patch
// radiosity solution: `samples` uniform points on the patch, each with a cosine-distributed
// direction wo on that side, each estimating outgoing_radiance (so for a diffuse patch it is the
// side's area-averaged radiance, for a glossy one its cosine-weighted mean over directions).
struct PatchEstimate {
  Rgb mean;
  Rgb std_error;  // per channel: sample standard deviation / sqrt(samples)
};
PatchEstimate estimate_patch_radiance(const PathTracer& tracer, size_t patch, bool front, int samples, Rng& rng,
                                      bool include_emission = true);

}  // namespace metrolux
