#pragma once
// The image pass (docs/DESIGN.md §8, paper §2.4 and §3): turns the solver's patch solution into
// the final image. Two modes.
//
// FINAL GATHER (the default, options.gather). For a camera sample whose primary ray hits x
// (side s) seen from w_eye:
//
//   pixel = Le_s + gather_reflected_radiance(x, w_eye)     N = options.gather_rays
//
// (render/gather.h): one emitter sample and N stratified BRDF-sampled gather rays at x, MIS by
// the power heuristic with the sample counts; each gather ray continues as the reference path
// tracer's estimator (render/path_tracer.h: an emitter sample and a BRDF sample per vertex, MIS;
// the same code, so the two methods treat mirrors and glossy lobes identically) ended early by
// SolutionGather: where a gather ray lands on a diffuse surface, not too close, the path takes
// the solution's smooth reflected radiance Ld there and stops. So direct light is per sample
// with the true BRDF (the gather rays are also the BRDF technique of the direct light),
// indirect light is N BRDF samples of the solution (diffuse and glossy lobes alike: a glossy or
// mirror x is shaded per sample, the paper's per-pixel eye term), and where the solution is
// least accurate (glossy surfaces seen by a gather ray, short rays into corners and contacts)
// the path bounces on. Nothing is counted twice: the solution's Ld holds only reflected light,
// emission found by a gather ray is the direct term's. Every term is >= 0, so is every pixel.
// All parts share the primary ray and the film's camera samples, whose number follows the
// budget (spp per pass; passes fixed, by time, or until film_noise <= target_noise).
//
// SMOOTH (--no-gather: gather = false): the earlier composition of three estimators,
//
//   pixel = Le_s + direct(x, w_eye)               per sample, cached (the state does not enter)
//         + max(0, Ld_ind(x) + C_ind,s * shape_s,j(w_eye))
//
// Ld_ind the indirect main part, smooth over the mesh (render/vertex_radiance.h), and the
// glossy indirect term (docs/DESIGN.md §8.3): its exact value would be C_ind,s times the
// step-weighted average over the post-burn-in iterations of shape_s,k(w_eye)
// (RadianceState::indirect_glossy_shape with iteration k's indirect representative). Instead of
// accumulating that average per pixel after every iteration, the pass keeps for every glossy side
// the camera can see M = options.glossy_spp SNAPSHOTS of the representative: slot j holds
// iteration k's with probability steps_k / (post-burn-in steps) (M independent weighted
// reservoirs of one item, on_iteration; the draws from (seed, iteration)), so that
// E[shape_s,j(w)] is exactly that average, for any w. Each camera sample evaluates one slot
// (stratified over the pixel's samples through its PixelSequence) with the final C_ind: one
// lobe evaluation per camera sample, from the camera sample's own primary ray, whatever the
// iteration count. Ld_ind and rep_ind/C_ind contain only light whose source radiance was
// reflected light, so light straight from an emitter appears only through the direct term. The
// max(0, .) keeps the pixel non-negative where the difference term over-subtracts (a bias of this
// mode only, measured in the tests; the gather has no difference term).
//
// Determinism: the image is a function of (state, options, the sequence of on_iteration calls)
// only, not of the thread count (unless a time budget decides the pass count).
//
// Cost: every part of a camera sample shares its primary ray; on_iteration does O(M) draws and
// copies the representatives of the glossy sides facing the camera into the slots it replaces
// (expected M (1 + ln iterations) copies per side over a whole solve), no ray and no lobe.
//
// Thread safety: on_iteration() and compose() may be called from different threads; a mutex
// serialises them. The RadianceState passed to compose() must not be modified while compose()
// runs (calling compose() from inside SolverCallbacks::on_iteration is safe).
#include "metrolux/image/image.h"
#include "metrolux/render/emitters.h"
#include "metrolux/render/film.h"
#include "metrolux/render/gather.h"
#include "metrolux/render/gather_guide.h"
#include "metrolux/render/path_tracer.h"
#include "metrolux/render/vertex_radiance.h"
#include "metrolux/scene/camera.h"
#include "metrolux/solver/radiance_state.h"
#include "metrolux/solver/solver.h"
#include "metrolux/util/bound.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

namespace metrolux {

// The image pass's settings: defaults here, limits as named constants, validate() checks them
// (the command line and scene files bind these fields through cli/settings.h).
struct ImagePassOptions {
  static constexpr int kMaxSpp = 1 << 20;
  static constexpr int kMaxDirectSamples = 4096;
  static constexpr int kMaxGlossySpp = 1024;
  static constexpr int kMaxGatherRays = 1024;
  static constexpr Bound<int> kSppRange{1, kMaxSpp};
  static constexpr Bound<int> kPassesRange{1, kMaxSpp};
  static constexpr Bound<int> kDirectSamplesRange{1, kMaxDirectSamples};
  static constexpr Bound<int> kGlossySppRange{0, kMaxGlossySpp};  // 0: no glossy indirect term
  static constexpr Bound<int> kGatherRaysRange{1, kMaxGatherRays};
  static constexpr Bound<float> kGatherDistanceRange{0.0f, 1e6f};
  static constexpr Bound<double> kNoiseRange{0.0, 1.0, false, true};  // 0: no noise target
  static constexpr Bound<double> kTimeRange{0.0, 1e6};                // 0: no time budget
  static constexpr Bound<int> kWaveSamplesRange{1, 1 << 16};

  static constexpr int kDefaultSpp = 8;
  // --- camera samples (both modes) -----------------------------------------------------------
  int spp = kDefaultSpp;               // camera samples per pixel per pass
  int passes = 1;                      // passes (an upper limit with a time budget or a noise target)
  double time_budget_seconds = 0;      // > 0: passes until this much time (FilmOptions)
  double target_noise = 0;             // > 0: passes until film_noise <= this (FilmOptions)
  SteadyClock::time_point deadline{};  // set: passes end at this instant (FilmOptions::deadline)
  // With target_noise: further passes only where tiles are above it (FilmOptions::adaptive). Off:
  // on the built-in cornell it lowered the RMSE by 15% at equal samples but doubled the relMSE
  // in the floor's shadows (tiles stop early on noise estimates of 8 samples).
  bool adaptive = false;
  // Called after every complete film pass with the image's noise estimate so far and its camera
  // samples (FilmOptions::on_pass), e.g. for a progress bar.
  std::function<void(double noise, long long samples)> on_pass;
  uint64_t seed = 1;
  int threads = 0;  // 0: all hardware threads
  PixelFilter filter = PixelFilter::box;
  float crease_angle_deg = kDefaultCreaseAngleDeg;  // smoothing of Ld / Ld_ind (vertex_radiance.h)
  std::atomic<bool>* cancel = nullptr;              // set -> tiles not started yet are rendered at 1
                                                    // spp (image complete, noisier; direct not cached)
  std::function<void(double)> progress;             // fraction of a compose() done, never concurrently

  // --- final gather (the default) ------------------------------------------------------------
  bool gather = true;
  int gather_rays = 4;  // stratified gather rays per camera sample (>= 1; docs/DESIGN.md §8.5)
  // The emitter sample and gather rays at the visible point stratified across all of a pixel's
  // camera samples (render/gather.h seq); false: independent per camera sample (for comparison).
  bool pixel_strata = true;
  float gather_short_factor = kDefaultGatherShortFactor;  // render/gather.h
  // Gather directions guided by the solution (render/gather_guide.h, docs/DESIGN.md §8.9):
  // fraction = the share of gather rays drawn from the guide at guided points (0: off).
  GatherGuideOptions guide;
  int max_depth = PathTracerOptions{}.max_depth;  // of the continued paths
  // The continued paths of a block traced together, each with its own random numbers
  // (GatherWave's breadth_first, docs/DESIGN.md §8.6); false: one after the other on the tile's
  // numbers (slower; the images of the sample-by-sample pass before the waves).
  bool breadth_first = true;

  // --- smooth mode (gather = false) ----------------------------------------------------------
  int direct_samples = 1;  // estimate_direct sample pairs per camera sample (>= 1)
  int glossy_spp = 16;     // representative snapshots per glossy side for the glossy indirect
                           // term (>= 0; 0: no glossy indirect term); see SMOOTH above

  // --- for tests and comparisons only ----------------------------------------------------
  bool diffuse_from_total_Ld = false;  // smooth mode: Ld (direct + indirect) for Ld_ind: counts
                                       // direct light twice (the wrong image the tests reject)
  bool glossy_per_patch = false;       // smooth mode: evaluate the glossy shape once per patch
                                       // side, toward the eye from the patch centroid (facets)
  bool clamp_negative = true;          // smooth mode: false keeps the raw (possibly negative) sum
  bool compute_variance = false;       // gather: fill ImagePassStats::variance_of_mean
  // Camera samples per block of the waves (docs/DESIGN.md §8.6; fewer with many gather rays, so
  // that a block holds at most kWaveRays of them). The image does not depend on it (tested).
  int wave_samples = static_cast<int>(kWaveSamples);
  static constexpr int kWaveRays = 2048;

  // Throws metrolux::Error "image.<field> must be in <range> (got <value>)".
  void validate() const;
};

struct ImagePassStats {
  double seconds = 0;            // this compose()
  double direct_seconds = 0;     // rendering the direct film (0 if it was cached)
  double indirect_seconds = 0;   // diffuse-indirect film + glossy composition
  long long primary_rays = 0;    // camera rays cast by this compose()
  size_t glossy_samples = 0;     // representative snapshots held (slots x glossy sides facing
                                 // the camera)
  long long glossy_steps = 0;    // post-burn-in solver steps the snapshots were drawn over
  int glossy_iterations = 0;     // post-burn-in iterations seen
  bool glossy_fallback = false;  // no post-burn-in iteration seen: the glossy term used the
                                 // state's current representative alone
  bool direct_cached = false;    // the direct film came from the cache
  int passes = 0;                // film passes of the gather image (or of the direct film)
  long long camera_samples = 0;  // camera samples of the gather image (or of the direct film)
  double noise = -1;             // film_noise of that film (-1 if not computed)
  Image variance_of_mean;        // gather with compute_variance: per pixel (FilmResult)
  Image stream_difference;       // ... and its signed root (FilmResult::stream_difference)
  Image direct;                  // compose(): Le + the direct light, from the same camera samples
                                 // as the image (image - direct is the indirect part)
  bool cancelled = false;
  GatherGuideStats guide;  // gather: the guide built for this compose() (zeros if off)
};

class ImagePass {
 public:
  // Casts no ray. In smooth mode finds the glossy sides the camera can see (the eye strictly
  // on the side's half-space, the triangle not wholly outside the view pyramid) for the
  // representative snapshots. Throws metrolux::Error on a
  // non-positive image size or options that fail validate().
  ImagePass(const World& world, const Camera& camera, const ImagePassOptions& options);
  ~ImagePass();
  ImagePass(const ImagePass&) = delete;
  ImagePass& operator=(const ImagePass&) = delete;

  // The solver callback (SolverCallbacks::on_iteration): for a post-burn-in iteration replaces
  // each snapshot slot with probability stats.steps / (post-burn-in steps so far) by the state's
  // indirect representatives (smooth mode; the gather keeps none). Burn-in iterations are
  // ignored (the solver discards them too).
  void on_iteration(const RadianceState& state, const IterationStats& stats);
  // A SolverCallbacks::on_iteration that forwards to this object.
  std::function<void(const RadianceState&, const IterationStats&)> iteration_callback();

  // The final (or current) image: gather_image, or in smooth mode direct + max(0, diffuse
  // indirect + glossy indirect).
  Image compose(const RadianceState& state, ImagePassStats* stats = nullptr) const;

  // The final-gather image (whatever options.gather says). Every pixel is finite and >= 0.
  Image gather_image(const RadianceState& state, ImagePassStats* stats = nullptr) const;

  // The parts of the smooth mode, each camera.width x camera.height:
  // Le + direct light (cached after the first call).
  Image direct_image(ImagePassStats* stats = nullptr) const;
  // Ld_ind (or Ld if diffuse_from_total_Ld) interpolated smoothly over the mesh.
  Image diffuse_indirect_image(const RadianceState& state, ImagePassStats* stats = nullptr) const;
  // Glossy indirect term alone (its own film of options.spp x passes, for tests and comparisons;
  // compose() evaluates it on the image's own camera samples): per camera sample on a side with
  // snapshots, C_ind,s * shape of one slot (0 for samples that missed or hit another side). If
  // no post-burn-in iteration was seen yet, uses the state's current representative:
  // difference_term(s, w_eye, indirect=true).
  Image glossy_image(const RadianceState& state, ImagePassStats* stats = nullptr) const;

  // Slots x glossy sides the camera can see (0 in gather mode or with glossy_spp = 0).
  size_t glossy_sample_count() const { return snapshots_.size(); }
  // Whether side s keeps snapshots (a glossy side the camera can see).
  bool has_glossy_snapshots(size_t s) const { return !row_of_side_.empty() && row_of_side_[s] != UINT32_MAX; }
  // The post-burn-in iteration (0, 1, ...) whose representatives slot j holds, -1 before any.
  int glossy_slot_iteration(int j) const;
  const ImagePassOptions& options() const { return options_; }

 private:
  // The viewer direction the glossy shape is evaluated toward: w_eye, or with
  // glossy_per_patch the direction from the patch centroid to the eye.
  Vec3 glossy_direction(size_t side, Vec3 w_eye) const;
  void build_snapshot_rows();
  // The glossy indirect term of one camera sample on `side` seen from w_eye (unit, toward the
  // eye); seq picks the slot. Caller holds glossy_mutex_.
  Rgb glossy_term(const RadianceState& state, size_t side, Vec3 w_eye, const PixelSequence& seq) const;
  // Ld_ind + glossy_term of the camera sample with primary hit `hit` along `ray`.
  Rgb indirect_term(const RadianceState& state, const VertexRadiance& vr, const Ray& ray, const Hit& hit,
                    const PixelSequence& seq) const;
  // Ld_ind (or Ld with diffuse_from_total_Ld) of the state per smooth vertex.
  VertexRadiance indirect_vertex_radiance(const RadianceState& state) const;
  FilmOptions film_options(uint64_t seed, double progress_from, double progress_to) const;
  // render_film's block_samples for camera samples that queue rays_per_sample rays each.
  size_t wave_block(int rays_per_sample) const;
  // One pass of options.spp camera samples of a cheap part (no time budget, no noise target),
  // from the seed derived with `salt`.
  // The camera sample's value is radiance(primary ray, its hit, seq) where the ray hits, else 0;
  // the primary rays are cast in waves.
  using HitRadianceFn = std::function<Rgb(const Ray& ray, const Hit& hit, const PixelSequence& seq)>;
  FilmResult part_film(uint64_t salt, double progress_from, double progress_to, const HitRadianceFn& radiance) const;
  // Le + the direct light (estimate_direct) of a block of camera samples, in waves; with `state`
  // and `vr` also aux[i] = indirect_term of sample i (the smooth mode's two films in one).
  void direct_block(std::span<const CameraSample> samples, Rng& rng, std::span<Rgb> L, std::span<Rgb> aux,
                    const RadianceState* state, const VertexRadiance* vr) const;
  // The glossy_* fields of the stats. Caller holds glossy_mutex_.
  void glossy_stats(ImagePassStats& stats) const;

  const World* world_;
  Camera camera_;
  CameraRays rays_;  // camera_.rays(), computed once
  ImagePassOptions options_;
  EmitterSampler emitters_;
  PathTracer tracer_;      // the gather's paths (max_depth from options)
  SmoothVertices smooth_;  // topology of the Ld_ind interpolation, built once
  // Snapshot slots: row_of_side_[s] is side s's row (UINT32_MAX: no snapshots), its slot j
  // snapshots_[row * M + j]; rows in the order of row_sides_. Guarded by glossy_mutex_.
  std::vector<uint32_t> row_of_side_, row_sides_;
  std::vector<Representative> snapshots_;
  std::vector<int> slot_iteration_;  // per slot, -1 before any
  long long glossy_steps_ = 0;
  int glossy_iterations_ = 0;
  mutable std::mutex glossy_mutex_;  // on_iteration vs the films that read the slots
  mutable std::mutex direct_mutex_;  // the direct cache (held while rendering it)
  mutable std::optional<Image> direct_cache_;
};

}  // namespace metrolux
