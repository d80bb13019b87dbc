#pragma once
// Direct illumination at a surface point (docs/DESIGN.md §8.1): reflected radiance toward
// wo of the light that arrives straight from the emitters, with the true BRDF. Two techniques
// combined by the power heuristic (Veach 1997, §9.2):
//   emitter sampling: y ~ EmitterSampler, shadow ray x -> y, pdf_w = pdf_a * r^2 / cos_y;
//   BRDF sampling:    wi ~ Brdfs::sample, ray cast; if it lands on an emitting side, that side's
//                     Le, with the emitter technique's pdf_w of the same point for the weight.
// Emission of x itself (a camera ray that hits an emitter) is not included: that is the caller's.
#include "metrolux/raycast/raycaster.h"
#include "metrolux/render/deferred.h"
#include "metrolux/render/emitters.h"
#include "metrolux/render/surface_point.h"

#include <vector>

namespace metrolux {

enum class DirectStrategy {
  mis,           // both techniques, power heuristic (the default; lowest variance)
  emitter_only,  // emitter sampling with weight 1 (for tests)
  brdf_only,     // BRDF sampling with weight 1 (for tests)
};

// Mean over `samples` (>= 1) pairs of techniques of the direct reflected radiance at x toward
// wo_world (unit, pointing away from the surface to the viewer). 0 if wo is below x's side or the
// scene has no emitter. Each sample draws a fixed count of random numbers per technique.
Rgb estimate_direct(const World& world, const EmitterSampler& emitters, const SurfacePoint& x, Vec3 wo_world, Rng& rng,
                    int samples = 1, DirectStrategy strategy = DirectStrategy::mis);

// --- The pieces, for next-event estimation with the shadow ray cast later ------------------

// One emitter-sampling contribution f * Le * cos_x / pdf_w, times the power-heuristic weight
// against BRDF sampling if `mis` (else weight 1), for the emitter point y given (drawn by
// emitters.sample from the caller's numbers), before its shadow ray: false (the contribution is
// 0 whatever the visibility: y behind x or x behind y's side; no ray) or true with `value` = the
// contribution if `shadow` is free and `shadow`, the ray to test (its occlusion makes it 0).
bool emitter_sample_unshadowed(const World& world, const SurfacePoint& x, Vec3 wo_world, const EmitterSample& y,
                               bool mis, Rgb& value, Ray& shadow);
// The same with y drawn from rng: always 4 numbers (u_select as a double), also when the scene
// has no emitter (then false).
bool emitter_sample_unshadowed(const World& world, const EmitterSampler& emitters, const SurfacePoint& x, Vec3 wo_world,
                               Rng& rng, bool mis, Rgb& value, Ray& shadow);

// Direct light at a block of points with their rays cast together (estimate_direct's numbers and
// sums, the same bits; docs/DESIGN.md §8.6): add() draws each point's numbers from rng and
// queues its rays, cast() casts them all, value() is then a point's estimate_direct.
class DirectWave {
 public:
  DirectWave() = default;
  DirectWave(const World& world, const EmitterSampler& emitters) { reset(world, emitters); }
  // Empties the wave for points of `world` (keeps the buffers, as GatherWave::reset).
  void reset(const World& world, const EmitterSampler& emitters);
  // Queues estimate_direct(x, wo_world, rng, samples, strategy); returns its index for value().
  size_t add(const SurfacePoint& x, Vec3 wo_world, Rng& rng, int samples = 1,
             DirectStrategy strategy = DirectStrategy::mis);
  void cast();
  Rgb value(size_t point) const;

 private:
  // One technique's sample: emitter, `value` if its shadow ray is free; BRDF, `value` = f times
  // the Le and MIS weight of the emitting side its ray lands on (brdf_value), 0 if none.
  struct Sample {
    Rgb value;
    int32_t shadow = -1;  // emitter technique: the shadow ray (ShadowWave index)
    int32_t ray = -1;     // BRDF technique: the ray (rays_ index)
    bool counts = false;  // false: 0 whatever its ray finds
    bool mis = true;
    float pdf_w = 0;  // BRDF technique: wi's density and wi . shading normal
    float cos_i = 0;
    Vec3 from;  // BRDF technique: the point the ray leaves
  };
  struct Point {
    uint32_t begin = 0, end = 0;  // its samples_
    int samples = 1;
  };
  Rgb brdf_value(const Sample& s) const;

  const World* world_ = nullptr;
  const EmitterSampler* emitters_ = nullptr;
  std::vector<Point> points_;
  std::vector<Sample> samples_;
  ShadowWave shadows_;
  std::vector<Ray> rays_;
  std::vector<Hit> hits_;
};

// Solid-angle density with which the emitter technique, from point `from`, produces the point
// hit by a ray leaving `from` along `dir` (0 if that side does not emit; for the sky, the density
// of the direction dir itself, EmitterSampler::environment_pdf_w). hit must be valid.
float emitter_pdf_w(const World& world, const EmitterSampler& emitters, Vec3 from, const Hit& hit, Vec3 dir);

}  // namespace metrolux
