#pragma once
// The final gather's end of a path (docs/DESIGN.md §8.5): where a gather ray from a
// camera sample's visible point lands on a surface whose patch solution can be trusted, the path
// stops there and takes the solution's reflected radiance; elsewhere it scatters on
// (render/path_tracer.h PathStop). A vertex y reached along a ray of length r is trusted iff
//   * y's material is diffuse (ks = 0, and its exact material Phong or Lambert,
//     Material::is_exactly_diffuse): the solution's Ld is then the whole reflected radiance
//     of y, direct + indirect, toward every direction (for glossy y the representative's
//     difference term is only a one-sample sketch of the lobe: mirrors, spheres);
//   * r >= short_factor * sqrt(A_y): the ray is not short against y's patch. Near corners and
//     contacts the light varies within a patch while the solution is one value per patch
//     (interpolated), so there one more bounce is traced instead.
// The value read is the side's reflected main part Ld (not Le: the emission a gather ray lands on
// is the direct term's, MIS-weighted), interpolated smoothly over the mesh
// (render/vertex_radiance.h). It is >= 0: every Ld of the solver is (solver/radiance_state.h
// glossy_weight), and an interpolation of non-negative values is.
#include "metrolux/render/deferred.h"
#include "metrolux/render/path_tracer.h"
#include "metrolux/render/vertex_radiance.h"
#include "metrolux/solver/radiance_state.h"

#include <vector>

namespace metrolux {

struct GuideCell;
class GatherGuide;

inline constexpr float kDefaultGatherShortFactor = 1.0f;

class SolutionGather final : public PathStop {
 public:
  // Reads Ld of `state` (copied into per-vertex values; the state may change afterwards) with
  // the interpolation topology `smooth` (build_smooth_vertices of world.mesh()).
  SolutionGather(const World& world, const RadianceState& state, const SmoothVertices& smooth,
                 float short_factor = kDefaultGatherShortFactor);

  bool stop(const SurfaceHit& y, Vec3 wo, float distance, Rgb& reflected) const override;

  // Whether a ray of length `distance` landing on `patch` may take the solution there.
  bool trusted(size_t patch, float distance) const;
  // The solution's reflected radiance at y (what stop() returns there when trusted), whether or
  // not y is trusted: >= 0, finite.
  Rgb value(const SurfaceHit& y) const;

 private:
  const World* world_;
  VertexRadiance reflected_;  // Ld per smooth vertex, both sides
  // Per patch: short_factor * sqrt(A) for a diffuse patch (ks = 0), +infinity for a glossy one
  // (one load decides trusted()).
  std::vector<float> min_distance_;
};

// The final gather at a camera sample's visible point x (docs/DESIGN.md §8.5): an unbiased
// estimate (given the solution's values) of the radiance x reflects toward wo_world (unit, on
// x's side), without x's emission. One emitter sample and n BRDF samples at x, combined by the
// power heuristic with the path tracer's weights, w_e = pdf_e^2 / (pdf_e^2 + pdf_b^2) for the
// emitter sample and 1 - w_e for each BRDF sample, which is then counted 1/n (weights that sum
// to 1 keep the estimator unbiased whatever the sample counts, Veach 1997, §9.2.2; the counts'
// own heuristic, (n pdf_b)^2, would hand the light to the BRDF samples where one emitter sample
// is far better: 5x the variance of n = 1 at a glossy highlight, measured; tested not to exceed it). The n BRDF
// samples are stratified (a jittered grid in the direction's two numbers for n = k^2, else
// n-rooks; the lobe choice in n strata, shuffled). Each BRDF-sampled gather ray adds the
// emission it lands on (weighted) and then either the known value there (stop->stop: the
// solution's, SolutionGather) or the path tracer's estimate of the radiance reflected there,
// continued from that vertex (PathTracer::outgoing_radiance with the same stop). n = 1 is the
// path tracer's own first bounce; stop = nullptr is a path tracer with n stratified BRDF samples
// at x (unbiased for the same radiance as PathTracer::outgoing_radiance: tested). With
// `direct_out`, *direct_out is set to the part of the returned value that arrives at x straight
// from an emitter (the emitter sample plus the MIS-weighted emission the BRDF rays hit): the same
// samples' direct/indirect split, as PathTracer::outgoing_radiance's `direct`.
//
// The rays are cast as GatherWave's (below) for this one point: n gather rays in one stream, then
// each vertex in order (rng drawn ray by ray), then the shadow rays in one stream.
//
// With `seq` (the camera sample's place in its pixel, render/film.h), the numbers of x's emitter
// sample and of the n gather rays' BRDF samples are instead points of the pixel's low-discrepancy
// sequences (one 3D sequence for the emitter sample, another for the gather rays, n consecutive
// points per camera sample): stratified across all the pixel's camera samples, so the penumbrae
// and the gathered light converge faster than with independent numbers; each point is uniform,
// so the estimate stays unbiased. The paths continued past the first gather vertex use rng.
//
// With `guide` (render/gather_guide.h, docs/DESIGN.md §8.9), at a point x it guides (a cell found)
// each gather ray's first number u0 chooses the technique: u0 < c (the guide's fraction) draws
// the direction from the cell with (u1, u2), else from the BRDF with ((u0 - c) / (1 - c), u1, u2);
// a non-delta direction weighs f cos / (c p_cell + (1 - c) p_brdf) either way (the one-sample
// balance heuristic), a delta one f cos / ((1 - c) p_brdf). The emission a gather ray lands on
// keeps the power-heuristic weight against the emitter sample computed with p_brdf (the weights
// still sum to 1 with the emitter sample's, which is unchanged), so the estimator is unbiased.
// Without a guide (or where it finds no cell) the numbers and the result are as before.
Rgb gather_reflected_radiance(const PathTracer& tracer, const PathStop* stop, const SurfacePoint& x, Vec3 wo_world,
                              int n, Rng& rng, Rgb* direct_out = nullptr, const PixelSequence* seq = nullptr,
                              const GatherGuide* guide = nullptr);

// The final gather of a block of visible points with their rays cast in waves (docs/DESIGN.md
// §8.6): add() queues each point's emitter sample (its shadow ray) and gather rays (drawing its
// numbers from rng or seq as gather_reflected_radiance does, in the points' order); cast() casts
// all gather rays in one stream, follows the paths they continue point by point and ray by ray
// (their BRDF rays one at a time, drawing from rng in that order), then casts every shadow ray
// of the block in one stream; reflected(i) is then gather_reflected_radiance of point i, the same
// float operations in the same order (bit for bit the same, if nothing drew from rng between
// the points' add() and their cast() but the points' own numbers in that order).
class GatherWave {
 public:
  GatherWave() = default;
  GatherWave(const PathTracer& tracer, const PathStop* stop, int n) { reset(tracer, stop, n); }
  // Empties the wave for points gathered with n rays by `tracer` and `stop` (keeps the buffers:
  // a wave reused block after block writes to memory that is in cache).
  // With breadth_first, cast() draws an Rng per continued path from rng (path_stream, in the
  // points' and rays' order) and traces all the block's continued paths together, each bounce's
  // rays in one stream; otherwise they go one after the other on rng itself (the numbers of
  // gather_reflected_radiance point by point).
  // With `guide`, the gather directions as gather_reflected_radiance's with that guide.
  void reset(const PathTracer& tracer, const PathStop* stop, int n, bool breadth_first = false,
             const GatherGuide* guide = nullptr);
  // Queues gather_reflected_radiance(x, wo_world, n, rng, seq)'s rays; returns the point's index.
  size_t add(const SurfacePoint& x, Vec3 wo_world, Rng& rng, const PixelSequence* seq);
  void cast(Rng& rng);
  // Point i's gather_reflected_radiance (its direct part in *direct_out if given).
  Rgb reflected(size_t point, Rgb* direct_out = nullptr) const;

 private:
  struct Point {
    Vec3 position;
    Rgb direct{0.0f};        // the emitter sample's contribution if its shadow ray is free
    int32_t shadow = -1;     // ... and that ray (-1 with direct = 0: no ray)
    Rgb direct_found{0.0f};  // MIS-weighted emission the gather rays hit (after cast)
    uint32_t ray_begin = 0, ray_end = 0;
  };
  struct GatherRay {
    Vec3 wi_world;
    float pdf_w;
    Rgb beta;              // f cos / pdf_w
    bool delta = false;    // a delta lobe's sample: the emission it lands on has MIS weight 1
    bool may_stop = true;  // false past glass the solution does not see through
    bool stopped = false;  // the path stopped at once with the stop's reflected radiance
    Rgb known{0.0f};       // ... that radiance
    uint32_t path = 0;     // else the continued path (paths_)
  };
  const PathTracer* tracer_ = nullptr;
  const PathStop* stop_ = nullptr;
  const GatherGuide* guide_ = nullptr;
  int n_ = 1;
  bool breadth_first_ = false;
  std::vector<Point> points_;
  std::vector<GatherRay> gather_;
  std::vector<Ray> rays_;
  std::vector<Hit> hits_;
  PathWave paths_;
  std::vector<Rng> path_rng_;  // breadth-first: the continued paths' own numbers
  ShadowWave shadows_;
};

// PixelSequence dimension labels of the gather's numbers.
inline constexpr uint32_t kSeqEmitterSample = 1, kSeqGatherRays = 2;

}  // namespace metrolux
