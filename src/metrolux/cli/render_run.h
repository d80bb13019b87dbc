#pragma once
// The render command's work from a loaded scene to the image in memory, in named phases that
// `metrolux render` (cli/render_command.cpp: parse, load, this, write the outputs) and the Python
// module (python/) both call, so that the same scene, settings and seed give the same image
// bit for bit from either.
//
// run_render_job's phases (render_run.cpp, one function each):
//   plan_run          the effective settings (defaults < the scene's "render" block < the
//                     caller's: RenderRequest::binding says which keys the caller set), the camera
//                     (the scene's or a framing one, make_render_camera), the --time deadline, and
//                     the checks that need them (memory, AOVs, the denoiser)
//   build_run_world   sky enclosure, tessellation (--patches auto: with the pilot solve;
//                     build_patch_world, which `info` uses too), BVH, tables, texture spread
//   render_guides     with denoise: the first-hit guides, their filter's time kept back from --time
//   budget_solver     the solver's share of what --time has left (and the interrupted pilot's cut)
//   record_run        the stats record's scene and options
//   trace_paths       the path tracer (the image without a solution), or
//   solve_and_image   Metropolis iteration or shooting, then the final gather, the smooth pass or
//                     the preview (image_of_state)
//   finish_image      the black-image check, the denoiser (denoise_image), the AOVs
//   finish_run        the memory figure
//
// Nothing here exits or writes a file (but --write-every's progressive image); messages go through
// util/log.h and the progress bars through RenderRequest::progress (off: none), with
// RenderRequest::observer told as well.
#include "metrolux/cli/settings.h"
#include "metrolux/image/image.h"
#include "metrolux/io/bake.h"
#include "metrolux/io/stats.h"
#include "metrolux/render/image_pass.h"
#include "metrolux/scene/scene.h"
#include "metrolux/solver/auto_patches.h"
#include "metrolux/solver/radiance_state.h"
#include "metrolux/util/progress.h"
#include "metrolux/util/timer.h"
#include "metrolux/world/world.h"

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace metrolux::cli {

// The AOVs (extra images) a render can give: albedo, normal, depth (first hit), direct, indirect
// (the image pass's split), noisy (the image before the denoiser), variance (per pixel, of the
// film's mean).
inline const std::vector<std::string> kAovNames = {"albedo",   "normal", "depth",   "direct",
                                                   "indirect", "noisy",  "variance"};

// Throws UsageError for AOVs the settings `e` cannot give (direct/indirect without the image pass,
// noisy without denoise, variance without a film's variance) and for a denoiser this build lacks.
void check_image_outputs(const std::vector<std::string>& aovs, const RunSettings& e, bool preview);

// The world a run solves on: with `auto_patches` the automatic patches and their pilot solve for
// `so` (solver/auto_patches.h; `cancel` stops the pilot; `carry_pilot` keeps the pilot's state as
// the solve's start), else the tessellation of `e`; BVH, tables, open areas. `render`
// (build_run_world) and `info` (scene_report.h, without the carry-over) both build it here.
struct PatchWorld {
  std::unique_ptr<World> world;
  AutoPatchStats auto_stats;                 // with auto_patches
  std::optional<RadianceState> pilot_state;  // the pilot's state carried over (auto_patches.h)
};
PatchWorld build_patch_world(Scene scene, const RunSettings& e, bool auto_patches, const SolverOptions& so,
                             const std::atomic<bool>* cancel, bool carry_pilot);

// What a long phase reports while it runs: phase "pilot" | "solve" | "image" | "path", the
// fraction of it done, the rays cast per second since it began and the image's relative noise
// estimate (render/film.h film_noise; -1 until a film pass has completed).
struct RunProgress {
  std::string phase;
  double fraction = 0;
  double rays_per_second = 0;
  double noise = -1;
};
using ProgressObserver = std::function<void(const RunProgress&)>;  // called from any thread

// Everything a render run needs besides the scene.
struct RenderRequest {
  std::string scene;                   // the scene's spec, for the record
  RunSettings settings;                // the caller's settings (cli/settings.h) ...
  SettingsBinding binding;             // ... and which of them the caller set (they win over the scene's)
  std::vector<float> eye, target, up;  // x,y,z or empty: the scene's camera (or a framing one)
  std::string output;                  // the image path: its extension sizes the --time reserve for the
                                       // writes (output_reserve_seconds); --write-every rewrites it
  double write_every = 0;              // > 0: rewrite `output` every this many seconds while solving
  PngOptions png;                      // of the --write-every images
  bool preview = false;                // the patch solution instead of the image pass
  bool no_image = false;               // solve only
  bool dry_run = false;                // stop after the checks (RenderResult::world is then null)
  std::vector<std::string> aovs;       // of kAovNames
  float exposure = 0;                  // for the record (the CLI's --exposure)
  bool tonemap = false;
  std::string bake;                     // for the record (the CLI's --bake)
  ProgressOptions progress;             // the bars on stderr (enabled = false: none)
  ProgressObserver observer;            // optional
  std::atomic<bool>* cancel = nullptr;  // set: every phase stops soon, the image still complete
};

// The result of a render run. `world` owns the tessellated scene the state refers to.
struct RenderResult {
  RunSettings settings;  // effective: after the scene's settings (spp as the image pass used it)
  Camera camera;
  std::unique_ptr<World> world;
  std::optional<RadianceState> state;  // the solution (none for the path tracer)
  Image image;                         // empty with no_image
  std::vector<ImageLayer> layers;      // the AOVs, in the order asked
  RunRecord record;                    // the stats record (timings.total up to the image)
  bool interrupted = false;            // the cancel flag stopped some phase
};

// Runs the phases above on `scene` (as loaded, with its lights applied). `start`: when the run
// began (a --time budget counts from there); `load_seconds` goes into the record. Throws
// metrolux::Error / UsageError for settings, a camera or a memory need that cannot work.
RenderResult run_render_job(const RenderRequest& request, Scene scene, SteadyClock::time_point start,
                            double load_seconds);

// The image of an already solved `state` seen by `camera` (an image pass of its own: the final
// gather, or the smooth pass without the glossy snapshots a solve feeds it (use glossy_spp 0 or
// run_render_job for those), or the preview), denoised if settings.denoise, with `aovs`; the part
// of run_render_job after a solve. `record` receives its image-pass entry.
struct SolutionImage {
  Image image;
  std::vector<ImageLayer> layers;
  ImagePassRecord record;
};
SolutionImage render_solution(const World& world, const RadianceState& state, const Camera& camera,
                              const RunSettings& settings, bool preview, const std::vector<std::string>& aovs,
                              const ProgressOptions& progress, const ProgressObserver& observer,
                              std::atomic<bool>* cancel);

// The scene's camera (or a framing one) with the size and field of view the caller or the
// scene's render block set, and the caller's eye/target/up. Throws UsageError for an unusable one.
Camera make_render_camera(const Scene& scene, const RenderRequest& request, const RunSettings& effective);
// `camera` with the width, height and fov of `effective` where set(key) says they were set, and
// the request's eye/target/up where given; checked as make_render_camera checks (messages name
// `name`). make_render_camera's second half; Solution.render (python/) re-aims a solve's camera.
Camera aim_camera(Camera camera, const RenderRequest& request, const RunSettings& effective,
                  const std::function<bool(const char*)>& set, const std::string& name);

// --exposure (stops, the PNG output and the bake colours) and --scale (metres per scene unit, the
// bake's positions).
inline constexpr Bound<float> kExposureRange{-64, 64};
inline constexpr Bound<float> kScaleRange{0, 1e6f, /*lo_open=*/true};

// The bake of a solved state (io/bake.h make_bake_mesh with the exposure in stops and the metres
// per scene unit), written atomically to `path` (.ply .gltf .glb) and logged; returned for the
// caller's record. Throws metrolux::Error naming the path.
BakeMesh write_solution_bake(const RadianceState& state, const std::string& path, float exposure, float scale);

}  // namespace metrolux::cli
