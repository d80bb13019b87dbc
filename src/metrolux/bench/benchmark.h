#pragma once
// The pieces of `metrolux bench compare` that are not command-line handling: the
// cached path-traced reference image, one run of each method under an equal-time or equal-ray
// budget, and the equal-time error ratios. The CLI (benchcli/bench_compare_command.cpp) loops over scenes and
// budgets; bench/bench_report.h formats the rows.
//
// What a "run" costs (MethodRun::seconds): everything that produces that method's image from the
// already built World (tessellation + BVH are shared by all methods and not counted):
//   metropolis / shooting: ImagePass construction (glossy G-buffer) + solve (with the image
//                          pass's per-iteration callback) + compose (direct film, diffuse
//                          indirect film, glossy term);
//   path:                  the path tracer's film.
#include "metrolux/image/compare.h"
#include "metrolux/image/image.h"
#include "metrolux/render/image_pass.h"
#include "metrolux/scene/camera.h"
#include "metrolux/scene/scene.h"
#include "metrolux/solver/solver.h"
#include "metrolux/world/world.h"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace metrolux {

// 64-bit FNV-1a (Fowler-Noll-Vo), the hash the reference cache keys use. Values are hashed by
// their bytes (floats by bit pattern), so a key is stable across runs and builds on one platform.
class Fnv1a {
 public:
  Fnv1a& bytes(const void* data, size_t size);
  Fnv1a& text(std::string_view s);  // the length, then the characters
  template <typename T>
  Fnv1a& value(const T& v) {
    return bytes(&v, sizeof(T));
  }
  uint64_t digest() const { return state_; }

 private:
  uint64_t state_ = 0xcbf29ce484222325ull;  // FNV-1a 64-bit offset basis
};

// What determines the reference image: the scene content (mesh positions, shading normals,
// triangles, material ids and every material parameter; not its name or path, so a moved file
// keeps its key), the camera (eye, target, up, fov, size), the reference spp, seed and path depth,
// and a format tag that is bumped when the path tracer's estimator changes.
struct ReferenceSpec {
  int spp = 1024;
  uint64_t seed = 0x5eedbe4c;  // differs from the runs' seeds: the reference's noise must be
                               // independent of the path-traced run it is compared with
  int max_depth = 64;
};
// 16 lower-case hex digits of the FNV-1a hash of all of the above.
std::string reference_cache_key(const Scene& scene, const Camera& camera, const ReferenceSpec& spec);
// "<stem>-<W>x<H>-<spp>spp-<key>.exr" with stem the scene's file stem (or built-in name), reduced
// to [A-Za-z0-9_-] so that it is a safe file name.
std::string reference_file_name(const std::string& scene_spec, const Camera& camera, const ReferenceSpec& spec,
                                const std::string& key);

struct ReferenceImage {
  Image image;
  std::string path;  // the cache file
  bool from_cache = false;
  double seconds = 0;  // rendering time (0 if from the cache)
};
// Reads `path` if it exists and holds a camera.width x camera.height image; otherwise renders
// spec.spp path-traced samples per pixel (PathTracer, one pass, `threads`) and writes the image
// to `path` (via a temporary file renamed into place, so an interrupted run leaves no truncated
// cache entry). Throws metrolux::Error naming the path if it cannot be written.
ReferenceImage load_or_render_reference(const World& world, const Camera& camera, const ReferenceSpec& spec,
                                        int threads, const std::string& path);

// The image-pass and solver settings shared by every run of a benchmark (the command line's,
// through cli/settings.h). A run sets the solver's method and budget itself; the path tracer
// uses image.seed and image.threads.
struct MethodSettings {
  SolverOptions solver;
  ImagePassOptions image;
  int path_spp_per_pass = 4;  // path tracer: 2x2-stratified passes until the time is up
};

struct MethodBudget {
  enum class Kind { time, rays } kind = Kind::time;
  double value = 1;  // seconds for the whole run, or solver transfer rays (steps)
  // Time budgets of solver methods: the solver gets value - image_seconds_estimate (at least
  // kMinSolverFraction of value), so that solve + image pass together take about `value`.
  double image_seconds_estimate = 0;
  // Time budgets with the final gather: the image pass renders passes until value is spent
  // (after the solve) instead of the planned spp (run_solver_method).
  bool image_by_time = false;
};
inline constexpr double kMinSolverFraction = 0.1;

// Seconds given to the solver for a time budget `total` when the image pass is expected to take
// `image_estimate`: max(total - image_estimate, kMinSolverFraction * total).
double solver_seconds_for(double total, double image_estimate);

// The image pass of an equal-time solver run. Its camera-sample noise does not shrink with the
// solver's time, so with a fixed spp it would put a floor under the error of both solver methods
// that the path tracer (whose spp grows with the time) does not have; instead it gets a share of
// the budget. Its time is modelled from one measured run at base_spp: fixed_seconds (the glossy
// G-buffer, independent of spp) plus compose_seconds * spp / base_spp (the films).
struct ImagePassPlan {
  int spp = 1;
  double seconds_estimate = 0;  // fixed_seconds + compose_seconds * spp / base_spp
};
// The largest spp in [1, max_spp] whose estimate is at most fraction * total (1 if none is);
// base_spp if fraction <= 0 (a fixed image pass) or compose_seconds <= 0 (nothing measured).
ImagePassPlan plan_image_pass(double total, double fraction, int base_spp, double fixed_seconds, double compose_seconds,
                              int max_spp = 4096);

struct MethodRun {
  std::string method;  // "metropolis", "shooting" or "path"
  MethodBudget budget;
  double seconds = 0;              // wall time of the whole run (see the file comment)
  double solver_seconds = 0;       // solve() alone (0 for path)
  double image_seconds = 0;        // image pass construction + compose, or the path film
  double image_fixed_seconds = 0;  // of which the construction (glossy G-buffer; 0 for path)
  double solver_time_budget = 0;   // the --time the solver was given (0: ray budget or path)
  int image_spp = 0;               // camera samples per pixel of the image pass (0 for path)
  long long steps = 0;             // solver transfer steps (0 for path)
  long long rays = 0;              // every solver ray (incl. chain re-evaluation), or every ray
                                   // the path tracer cast (camera, shadow, bounce)
  long long camera_samples = 0;    // camera samples of the image pass films / the path film
  int path_passes = 0;
  double mrays_per_s = 0;  // rays / (solver or path film) seconds / 1e6
  Image image;
};

// One solver run (metropolis or shooting) with the image pass, as `metrolux render` does it;
// start_state (optional): the solver's starting state (solve(), e.g. carried over by auto patches).
MethodRun run_solver_method(const World& world, const Camera& camera, SolverMethod method, const MethodBudget& budget,
                            const MethodSettings& settings, const RadianceState* start_state = nullptr);
// One path-tracer run with film time budget budget.value (budget.kind must be time).
MethodRun run_path_method(const World& world, const Camera& camera, const MethodBudget& budget,
                          const MethodSettings& settings);

// A run with its error against the reference.
struct ScoredRun {
  std::string scene;
  MethodRun run;
  ImageDiff error;
  double raw_mrays_per_s = 0;  // measure_raw_throughput on the same mesh and thread count
};

// Equal-budget error ratios of one scene and budget: relMSE(metropolis) / relMSE(other).
struct ErrorRatio {
  std::string scene;
  MethodBudget::Kind kind = MethodBudget::Kind::time;
  double budget = 0;
  std::optional<double> metropolis_over_shooting;  // absent if a run is missing or the
  std::optional<double> metropolis_over_path;      // denominator is 0 or not finite
  // The reference's own noise R (reference_noise) and the ratio of the errors net of it,
  // max(relMSE_m - R, 0) / (relMSE_p - R); absent without a reference spp or if relMSE_p <= R.
  double reference_noise = 0;
  std::optional<double> metropolis_over_path_net;
};
// One ErrorRatio per (scene, budget kind, budget value) that has a metropolis run, in the order
// of first appearance in `runs`; reference_spp > 0 adds the net ratios.
std::vector<ErrorRatio> error_ratios(const std::vector<ScoredRun>& runs, int reference_spp = 0);

// The part of a relMSE against the reference that is the reference's own noise. The reference is
// the path tracer's estimator at S = reference_spp spp, so a path run at s spp (independent
// seed) has expected relMSE v/s + v/S for the same per-sample variance v: its reference part is
// relMSE * s / (s + S). Every run's relMSE carries the same R, which puts a floor under all of
// them and pulls every ratio toward 1 as the budgets grow. Taken from the scene's path run with
// the most camera samples (pixels = the image's); 0 if the scene has none.
double reference_noise(const std::vector<ScoredRun>& runs, const std::string& scene, int reference_spp);

const char* to_string(MethodBudget::Kind kind);  // "time" / "rays"

}  // namespace metrolux
