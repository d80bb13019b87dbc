#pragma once
// The image pass (ALGORITHM.md §6, paper §2.4 and §3): turns the solver's patch solution into
// the final image. For a camera sample whose primary ray hits side s at x:
//
//   pixel = Le_s                                   emitter seen directly
//         + direct(x, w_eye)                       per sample: estimate_direct (emitter + BRDF
//                                                  sampling, MIS), true BRDF incl. glossy
//         + Ld_ind(x)                              indirect main part, smooth over the mesh
//                                                  (render/vertex_radiance.h)
//         + C_ind,s * avg_steps[shape_s(w_eye)]    indirect glossy part, per pixel
//
// where shape_s(w) = E_rep ⊙ Δf(w_rep, w) / Lum(E_rep ⊙ Δa(w_rep)) of the side's indirect
// representative (RadianceState::indirect_glossy_shape). Ld_ind and rep_ind/C_ind only contain
// light whose source radiance was reflected light, so light that comes straight from an
// emitter appears only through the direct term (no double counting).
//
// THREE ESTIMATORS. The pixel integral is split into parts estimated independently:
//  * "direct" (Le + direct): render_film with options.spp stratified samples per pixel and
//    options.direct_samples emitter/BRDF sample pairs per camera sample. It does not depend
//    on the radiance state, so it is rendered once (on the first compose) and cached.
//  * "diffuse indirect" (Ld_ind interpolated): render_film with options.spp samples, primary
//    rays only; re-rendered from the state on every compose (cheap: one ray per sample).
//  * "glossy indirect": a G-buffer of options.glossy_spp fixed stratified primary samples per
//    pixel, cast once in the constructor; only samples that hit glossy materials are kept, each
//    with (side, w_eye, pixel) and an accumulator. on_iteration() adds, for every post-burn-in
//    iteration, stats.steps * shape_s(w_eye) to it; compose() divides by the post-burn-in steps
//    and multiplies by the final C_ind of the side (ALGORITHM.md §6, lazily per iteration: the
//    representative in force at the end of an iteration stands for all its steps).
// Each is an unbiased estimator of its part of the pixel integral (same box/tent filter), so
// the sum is one too.
//
// Determinism: the image is a function of (state, options, the sequence of on_iteration calls)
// only, not of the thread count.
//
// Thread safety: on_iteration() and compose() may be called from different threads; a mutex
// serialises them. The RadianceState passed to compose() must not be modified while compose()
// runs (calling compose() from inside SolverCallbacks::on_iteration is safe).
#include "metrolux/image/image.h"
#include "metrolux/render/emitters.h"
#include "metrolux/render/film.h"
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
  static constexpr Bound<int> kSppRange{1, kMaxSpp};
  static constexpr Bound<int> kDirectSamplesRange{1, kMaxDirectSamples};
  static constexpr Bound<int> kGlossySppRange{0, kMaxGlossySpp};  // 0: no glossy indirect term

  static constexpr int kDefaultSpp = 8;  // the `render` default
  int spp = kDefaultSpp;   // camera samples per pixel of the direct and diffuse-indirect films
  int direct_samples = 1;  // estimate_direct sample pairs per camera sample (>= 1)
  int glossy_spp = 4;      // fixed G-buffer samples per pixel for the glossy indirect term (>= 0;
                           // 0: no glossy indirect term)
  uint64_t seed = 1;
  int threads = 0;         // 0: all hardware threads
  PixelFilter filter = PixelFilter::box;
  float crease_angle_deg = kDefaultCreaseAngleDeg;  // smoothing of Ld_ind (vertex_radiance.h)
  std::atomic<bool>* cancel = nullptr;      // set -> stop rendering tiles (image incomplete)
  std::function<void(double)> progress;     // fraction of a compose() done, never concurrently

  // --- for tests and comparisons only ----------------------------------------------------
  bool diffuse_from_total_Ld = false;  // use Ld (direct + indirect) instead of Ld_ind: counts
                                       // direct light twice (the wrong image the tests reject)
  bool glossy_per_patch = false;       // evaluate the glossy shape once per patch side, toward
                                       // the eye from the patch centroid (Gouraud-like facets)

  // Throws metrolux::Error "image.<field> must be in <range> (got <value>)".
  void validate() const;
};

struct ImagePassStats {
  double seconds = 0;             // this compose()
  double direct_seconds = 0;      // rendering the direct film (0 if it was cached)
  double indirect_seconds = 0;    // diffuse-indirect film + glossy composition
  long long primary_rays = 0;     // camera rays cast by this compose()
  size_t glossy_samples = 0;      // G-buffer entries (primary samples on glossy materials)
  long long glossy_steps = 0;     // post-burn-in solver steps accumulated into the G-buffer
  int glossy_iterations = 0;      // post-burn-in iterations accumulated
  bool glossy_fallback = false;   // no post-burn-in iteration seen: the glossy term used the
                                  // state's current representative alone
  bool direct_cached = false;     // the direct film came from the cache
  bool cancelled = false;
};

class ImagePass {
 public:
  // Casts the glossy G-buffer (camera.width x camera.height pixels, options.glossy_spp samples
  // each). Throws metrolux::Error on a non-positive image size or options that fail validate().
  ImagePass(const World& world, const Camera& camera, const ImagePassOptions& options);
  ~ImagePass();
  ImagePass(const ImagePass&) = delete;
  ImagePass& operator=(const ImagePass&) = delete;

  // The solver callback (SolverCallbacks::on_iteration): for a post-burn-in iteration adds
  // stats.steps * indirect_glossy_shape(side, w_eye) to every G-buffer entry. Burn-in
  // iterations are ignored (their averages are discarded by the solver too).
  void on_iteration(const RadianceState& state, const IterationStats& stats);
  // A SolverCallbacks::on_iteration that forwards to this object.
  std::function<void(const RadianceState&, const IterationStats&)> iteration_callback();

  // The final (or current) image: direct + diffuse indirect + glossy indirect.
  Image compose(const RadianceState& state, ImagePassStats* stats = nullptr) const;

  // The parts, each camera.width x camera.height (compose() is their sum):
  // Le + direct light (cached after the first call).
  Image direct_image(ImagePassStats* stats = nullptr) const;
  // Ld_ind (or Ld if diffuse_from_total_Ld) interpolated smoothly over the mesh.
  Image diffuse_indirect_image(const RadianceState& state, ImagePassStats* stats = nullptr) const;
  // Glossy indirect term: per pixel, the mean over its glossy_spp G-buffer samples (0 for
  // samples that missed or hit a non-glossy side) of C_ind,s * accumulated shape / steps. If no
  // post-burn-in iteration was accumulated yet, uses the state's current representative:
  // difference_term(s, w_eye, indirect=true).
  Image glossy_image(const RadianceState& state, ImagePassStats* stats = nullptr) const;

  size_t glossy_sample_count() const { return gbuffer_.size(); }
  const ImagePassOptions& options() const { return options_; }

 private:
  struct GlossySample {
    uint32_t side;
    uint32_t pixel;
    Vec3 w_eye;        // unit, from the surface toward the eye (world)
    Rgbd accumulator;  // sum over post-burn-in iterations of steps * shape(side, w_eye)
  };
  // The viewer direction the glossy shape is evaluated toward: g.w_eye, or with
  // glossy_per_patch the direction from the patch centroid to the eye.
  Vec3 glossy_direction(const GlossySample& g) const;
  void build_gbuffer();
  FilmOptions film_options(uint64_t seed, double progress_from, double progress_to) const;

  const World* world_;
  Camera camera_;
  ImagePassOptions options_;
  EmitterSampler emitters_;
  SmoothVertices smooth_;          // topology of the Ld_ind interpolation, built once
  std::vector<GlossySample> gbuffer_;
  long long glossy_steps_ = 0;                 // guarded by glossy_mutex_, like gbuffer_
  int glossy_iterations_ = 0;
  mutable std::mutex glossy_mutex_;            // on_iteration vs glossy_image
  mutable std::mutex direct_mutex_;            // the direct cache (held while rendering it)
  mutable std::optional<Image> direct_cache_;
};

}  // namespace metrolux
