// The render command's phases (render_run.h), shared by `metrolux render` and the Python module.
#include "metrolux/cli/render_run.h"

#include "metrolux/cli/common.h"
#include "metrolux/cli/light_options.h"
#include "metrolux/image/denoise.h"
#include "metrolux/io/bake.h"
#include "metrolux/raycast/ray_counter.h"
#include "metrolux/render/aov.h"
#include "metrolux/render/framing.h"
#include "metrolux/render/patch_view.h"
#include "metrolux/render/path_tracer.h"
#include "metrolux/scene/lights.h"
#include "metrolux/scene/loader_util.h"
#include "metrolux/solver/solver.h"
#include "metrolux/solver/solver_memory.h"
#include "metrolux/util/cluster.h"
#include "metrolux/util/interrupt.h"
#include "metrolux/util/log.h"
#include "metrolux/util/memory_budget.h"
#include "metrolux/world/portal_view.h"

#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

namespace metrolux::cli {
namespace {

constexpr long long kRaysAfterInterruptedPilot = 20000;

// --time S is the whole command's wall-clock budget, load to written file. The solver gets this
// share of what is left after the scene and the world are built (the pilot of --patches auto
// included), the image pass the rest up to the deadline: the final gather reads the solution
// through one bounce, so the image's samples matter more than the solver's (the smooth mode
// shows the solution directly and splits evenly); --no-image and --preview give it all.
constexpr double kSolverShareGather = 0.2, kSolverShareSmooth = 0.5, kSolverShareAlone = 0.95;

// Seconds kept back at the end of a --time budget for what follows the image pass (the film's
// final sums, the black-image check, the writes): per pixel of each image written (the beauty and
// one per AOV), a PNG ~0.25 us (sRGB encoding and deflate) and an EXR or PFM ~0.2 us on the idle
// 2-core machine (what `render --time` left over after its deadline at 800x600), doubled for a
// loaded one, and a fixed margin. (A flat 0.8 us per pixel ended an 800x600 `render room --time 2` 15% early.)
double output_reserve_seconds(const Camera& camera, const std::string& output, size_t aovs) {
  const double per_pixel = lower_extension(output) == ".png" ? 0.5e-6 : 0.4e-6;
  const double pixels = static_cast<double>(camera.width) * static_cast<double>(camera.height);
  return 0.05 + per_pixel * pixels * static_cast<double>(1 + aovs);
}

// Camera samples per pixel of the first-hit guides (at most; fewer if the spp is lower).
constexpr int kGuideSpp = 4;
// The cross filter's time over the guides' (render_first_hit_guides at kGuideSpp): 1.7 at
// 320x240 and 256x256 (docs/DESIGN.md §8.7), 2 with a margin.
constexpr double kFilterPerGuideSeconds = 2.0;

// One phase's progress: the bar on stderr (if its options allow) and the observer.
class PhaseProgress {
 public:
  PhaseProgress(std::string phase, const ProgressOptions& options, const ProgressObserver& observer)
      : phase_(std::move(phase)), bar_(phase_, options), observer_(observer), rays_start_(total_rays_cast()) {}
  void update(double fraction) {
    bar_.update(fraction);
    fraction_ = fraction;
    notify();
  }
  // The film's noise estimate, beside the target it stops at (0: none).
  void set_noise(double noise, double target) {
    bar_.set_note(target > 0 ? fmt::format("noise {:.4f} of {:.4g}", noise, target)
                             : fmt::format("noise {:.4f}", noise));
    noise_ = noise;
    notify();
  }
  void finish() { bar_.finish(); }

 private:
  void notify() {
    if (!observer_) return;
    const double elapsed = bar_.elapsed_seconds();
    const double rays = static_cast<double>(total_rays_cast() - rays_start_);
    observer_({phase_, fraction_.load(), elapsed > 0 ? rays / elapsed : 0.0, noise_.load()});
  }
  std::string phase_;
  ProgressBar bar_;
  const ProgressObserver& observer_;
  uint64_t rays_start_;
  std::atomic<double> fraction_{0}, noise_{-1};
};

// The image pass's progress, made when its compose starts (the smooth pass exists before the
// solve, and its callbacks with it).
struct ImageProgressSlot {
  std::unique_ptr<PhaseProgress> bar;
};

void attach_image_progress(ImagePassOptions& ipo, const std::shared_ptr<ImageProgressSlot>& slot) {
  ipo.progress = [slot](double f) {
    if (slot->bar) slot->bar->update(f);
  };
  ipo.on_pass = [slot, target = ipo.target_noise](double noise, long long) {
    if (slot->bar) slot->bar->set_noise(noise, target);
  };
}

// Refuses a render that cannot fit in memory (util/memory_budget.h) before the long work: per
// pixel the films' double sums and the image pass's float images (~120 bytes); per patch the solver
// state (solver_bytes_per_patch, with the glossy share of the patches taken as the glossy share of
// the input triangles), ~100 bytes of mesh, BVH and patch tables (what memory_footprint measures
// once the world is built: about 82 on the built-in scenes) and with --no-gather the glossy
// snapshots (glossy_spp representatives per glossy patch, as if every one faced the camera).
void check_memory(const Scene& scene, const Camera& camera, const RunSettings& e) {
  const uint64_t pixels = static_cast<uint64_t>(camera.width) * static_cast<uint64_t>(camera.height);
  const uint64_t patches =
      std::max<uint64_t>(static_cast<uint64_t>(e.tessellation.target_patches), scene.mesh.triangle_count());
  uint64_t image_bytes = pixels * 120;
  size_t glossy_triangles = 0;
  for (uint32_t id : scene.mesh.material_ids)
    glossy_triangles += id < scene.materials.size() && scene.materials[id].is_glossy() ? 1 : 0;
  const auto glossy_patches =
      static_cast<size_t>(std::ceil(static_cast<double>(patches) * static_cast<double>(glossy_triangles) /
                                    static_cast<double>(std::max<size_t>(1, scene.mesh.triangle_count()))));
  const uint64_t patch_bytes =
      patches * static_cast<uint64_t>(std::ceil(solver_bytes_per_patch(patches, glossy_patches) + 100));
  if (!e.path() && !e.image.gather)
    image_bytes += glossy_patches * sizeof(Representative) * static_cast<uint64_t>(e.image.glossy_spp);
  require_memory(image_bytes + patch_bytes,
                 fmt::format("{}: a {}x{} image ({}) of about {} patches ({})", scene.name, camera.width, camera.height,
                             format_bytes(image_bytes), patches, format_bytes(patch_bytes)));
}

void log_open_area(const OpenAreaStats& st) {
  if (st.buried_sides + st.partial_sides == 0) {
    log::info("contacts: no buried regions ({} cells probed, {:.2f} s)", st.cells, st.seconds);
    return;
  }
  log::info("contacts: {} sides buried, {} partly ({:.4g} area taken out; {} cells, {} probe rays, {:.2f} s)",
            st.buried_sides, st.partial_sides, st.buried_area, st.cells, st.probe_rays, st.seconds);
}

nlohmann::json vec_json(Vec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }

bool wants(const std::vector<std::string>& aovs, const char* name) {
  return std::find(aovs.begin(), aovs.end(), name) != aovs.end();
}

bool wants_variance(const RunSettings& e, const std::vector<std::string>& aovs) {
  return e.denoise || wants(aovs, "variance");
}

// The first-hit images (albedo, normal, depth, emission) of one camera, each rendered once at
// min(spp, kGuideSpp) samples per pixel: the denoiser's guides and the first-hit AOVs.
class FirstHitImages {
 public:
  FirstHitImages(const World& world, const Camera& camera, const RunSettings& e) : world_(world), camera_(camera) {
    film_.spp = e.spp > 0 ? std::min(e.spp, kGuideSpp) : kGuideSpp;
    film_.seed = e.seed;
    film_.threads = e.threads;
  }
  // The four at once (render_first_hit_guides: two films instead of four); returns the seconds.
  double render_all() {
    const auto t0 = SteadyClock::now();
    FirstHitGuides g = render_first_hit_guides(world_, camera_, film_);
    images_.emplace("albedo", std::move(g.albedo));
    images_.emplace("normal", std::move(g.normal));
    images_.emplace("depth", std::move(g.depth));
    images_.emplace("emission", std::move(g.emission));
    return seconds_since(t0);
  }
  const Image& get(const std::string& name) {
    auto it = images_.find(name);
    if (it != images_.end()) return it->second;
    const FirstHitAov kind = name == "albedo"   ? FirstHitAov::albedo
                             : name == "normal" ? FirstHitAov::normal
                             : name == "depth"  ? FirstHitAov::depth
                                                : FirstHitAov::emission;
    return images_.emplace(name, render_first_hit_aov(world_, camera_, kind, film_)).first->second;
  }

 private:
  const World& world_;
  Camera camera_;
  FilmOptions film_;
  std::map<std::string, Image> images_;
};

// An image pass's output before the denoiser and the AOV layers.
struct RawImage {
  Image image;
  std::optional<Image> direct_part;                  // Le + direct, for the direct/indirect AOVs
  std::optional<Image> variance, stream_difference;  // the film's (denoise, the variance AOV)
  ImagePassRecord record;
};

// Denoises raw.image in place with the guides (e.denoise); returns the image before, and the
// stats record's "denoise" object in `record` (null: none wanted).
Image denoise_image(RawImage& raw, FirstHitImages& guides, const RunSettings& e, double guide_seconds,
                    nlohmann::json* record) {
  DenoiseInput in;
  in.color = &raw.image;
  in.variance = raw.variance ? &*raw.variance : nullptr;
  in.stream_difference = raw.stream_difference ? &*raw.stream_difference : nullptr;
  in.albedo = &guides.get("albedo");
  in.normal = &guides.get("normal");
  in.depth = &guides.get("depth");
  in.emission = &guides.get("emission");
  DenoiseOptions dopt;
  dopt.threads = e.threads;
  DenoiseResult dr = make_denoiser(e.denoiser, dopt)->denoise(in);
  // Both from the film's streams (image/denoise.h): the same estimate before and after.
  const double before = raw.variance ? relative_noise_of(raw.image, *raw.variance) : -1.0;
  const double after = dr.variance.pixels.empty() ? -1.0 : relative_noise_of(dr.image, dr.variance);
  if (record)
    *record = {{"method", dr.method},
               {"guides", dr.guides},
               {"iterations", dr.iterations},
               {"seconds", dr.seconds},
               {"guide_seconds", guide_seconds},
               {"noise_before", before},
               {"noise_after", after}};
  log::info("denoise: {} ({} passes; guides {}) in {:.2f} s (+{:.2f} s for the guides); noise estimate {} -> {}",
            dr.method, dr.iterations, fmt::join(dr.guides, ", "), dr.seconds, guide_seconds,
            before >= 0 ? fmt::format("{:.4f}", before) : std::string("n/a"),
            after >= 0 ? fmt::format("{:.4f}", after) : std::string("n/a"));
  Image noisy = std::move(raw.image);
  raw.image = std::move(dr.image);
  return noisy;
}

// The AOV layers: the first-hit guides, the image before the denoiser, the film's variance, the
// image pass's split (indirect = the unbiased image - direct).
std::vector<ImageLayer> make_aov_layers(const RawImage& raw, const std::optional<Image>& noisy, FirstHitImages& guides,
                                        const std::vector<std::string>& aovs) {
  std::vector<ImageLayer> layers;
  for (const std::string& name : aovs) {
    ImageLayer layer{name, {}};
    if (name == "albedo" || name == "normal" || name == "depth") {
      layer.image = guides.get(name);
    } else if (name == "noisy") {
      if (!noisy) usage_fail("--aov noisy: the undenoised image is the output itself without --denoise");
      layer.image = *noisy;
    } else if (name == "variance") {
      if (!raw.variance) usage_fail("--aov variance: this image pass kept no per-pixel variance");
      layer.image = *raw.variance;
    } else if (name == "direct" || name == "indirect") {
      if (!raw.direct_part) usage_fail("--aov {}: the direct/indirect split comes from the image pass", name);
      layer.image = *raw.direct_part;
      const Image& total = noisy ? *noisy : raw.image;  // the split of the unbiased image
      if (name == "indirect")
        for (size_t i = 0; i < total.pixels.size(); ++i)
          layer.image.pixels[i] = total.pixels[i] - raw.direct_part->pixels[i];
    } else {
      usage_fail("aov '{}': unknown (expected {})", name, fmt::join(kAovNames, ", "));
    }
    layers.push_back(std::move(layer));
  }
  return layers;
}

// The image written and its layers: raw denoised if e.denoise, then the AOVs.
SolutionImage finish_image(RawImage raw, FirstHitImages& guides, const RunSettings& e,
                           const std::vector<std::string>& aovs, double guide_seconds, nlohmann::json* record) {
  std::optional<Image> noisy;  // the image before the denoiser
  if (e.denoise) noisy = denoise_image(raw, guides, e, guide_seconds, record);
  SolutionImage out;
  out.layers = make_aov_layers(raw, noisy, guides, aovs);
  out.image = std::move(raw.image);
  out.record = raw.record;
  return out;
}

// The image of a solved state: the final gather (made here), the smooth pass `smooth` (made
// before the solve, which fed it its glossy snapshots) or the preview (ipo.compute_variance: the
// gather's film keeps its variance). `solve_interrupted`: the gather renders one quick pass.
RawImage image_of_state(const World& world, const RadianceState& state, const Camera& camera, const RunSettings& e,
                        ImagePassOptions ipo, std::unique_ptr<ImagePass> smooth,
                        const std::shared_ptr<ImageProgressSlot>& slot, bool preview,
                        const std::vector<std::string>& aovs, const ProgressOptions& progress,
                        const ProgressObserver& observer, std::atomic<bool>* cancel, bool solve_interrupted) {
  RawImage out;
  std::unique_ptr<ImagePass> pass = std::move(smooth);
  const auto t0 = std::chrono::steady_clock::now();
  if (!preview && ipo.gather) {
    // Interrupted while solving: a quick image of what was solved (one pass; with the flag
    // still set the film renders it at 1 spp, film.h cancel_fill_spp). A first Ctrl-C during
    // the gather stops it the same way; a second signal ends the process (util/interrupt.h).
    if (solve_interrupted) {
      ipo.passes = 1;
      ipo.time_budget_seconds = ipo.target_noise = 0;
      ipo.deadline = {};
    }
    ipo.cancel = cancel;
    pass = std::make_unique<ImagePass>(world, camera, ipo);
  }
  if (pass) {
    slot->bar = std::make_unique<PhaseProgress>("image", progress, observer);
    ImagePassStats ips;
    out.image = pass->compose(state, &ips);
    // Only for the direct/indirect AOVs: cached by the smooth pass's compose; the final gather
    // renders it as a film of its own (its own samples, so `indirect` = image - direct is an
    // unbiased but noisy split there).
    if (wants(aovs, "direct") || wants(aovs, "indirect")) out.direct_part = std::move(ips.direct);
    if (ipo.compute_variance && !ips.variance_of_mean.pixels.empty()) {
      out.variance = std::move(ips.variance_of_mean);
      out.stream_difference = std::move(ips.stream_difference);
    }
    slot->bar->finish();
    const double seconds = seconds_since(t0);
    out.record = ImagePassRecord{"image_pass", ips.seconds, ips.primary_rays, std::max(1, ips.passes), ips.cancelled};
    const long long pixels = static_cast<long long>(camera.width) * camera.height;
    if (ipo.gather)
      log::info("image pass: final gather, {} spp ({} passes, {} gather rays each){}, in {:.2f} s",
                ips.camera_samples / pixels, ips.passes, ipo.gather_rays,
                ips.noise >= 0 ? fmt::format(", noise {:.4f}", ips.noise) : std::string(), seconds);
    if (ipo.gather && ipo.guide.fraction > 0)
      log::info("gather guide: {} cells from {} visible points, {} rays in {:.2f} s, fraction {}", ips.guide.cells,
                ips.guide.points, ips.guide.rays, ips.guide.seconds, ipo.guide.fraction);
    if (!ipo.gather)
      log::info("image pass: smooth Ld_ind, {} spp, {} direct samples, {} glossy snapshots in {:.2f} s",
                ips.camera_samples / pixels, ipo.direct_samples, ips.glossy_samples, seconds);
  } else {
    log::info("preview: the patch solution Le + Ld with interpolated shading (no per-pixel direct light)");
    VertexRadiance radiance = vertex_radiance_of(state);
    PatchViewOptions pv;
    pv.spp = e.spp;
    pv.seed = e.seed;
    pv.threads = e.threads;
    PatchViewStats pv_stats;
    out.image = render_patch_view(world, camera, state, radiance, pv, &pv_stats);
    out.record = ImagePassRecord{"patch_preview", pv_stats.seconds, pv_stats.rays, 1, pv_stats.interrupted};
  }
  return out;
}

// The image pass's options: `spp` given, or passes of kImagePassSpp by image_noise / image_time
// (`budgeted`); e.spp is set to the per-pass count the image pass uses.
ImagePassOptions image_pass_settings(RunSettings& e, bool budgeted) {
  if (budgeted) e.spp = kImagePassSpp;
  ImagePassOptions ipo = e.image_pass_options();
  if (budgeted) e.apply_image_budget(ipo);
  return ipo;
}

}  // namespace

void check_image_outputs(const std::vector<std::string>& aovs, const RunSettings& e, bool preview) {
  for (const auto& name : aovs) {
    if ((name == "direct" || name == "indirect") && (preview || e.path()))
      usage_fail("--aov {}: the direct/indirect split comes from the image pass (not --preview or --method path)",
                 name);
    if (name == "noisy" && !e.denoise)
      usage_fail("--aov noisy: the undenoised image is the output itself without --denoise");
    if (name == "variance" && (preview || (!e.path() && !e.image.gather)))
      usage_fail(
          "--aov variance: the per-pixel variance comes from the final gather's or the path tracer's film "
          "(not --preview or --no-gather)");
  }
  if (e.denoise) {
    try {
      make_denoiser(e.denoiser);
    } catch (const Error& err) {
      usage_fail("--denoiser: {}", err.what());
    }
  }
}

PatchWorld build_patch_world(Scene scene, const RunSettings& e, bool auto_patches, const SolverOptions& so,
                             const std::atomic<bool>* cancel, bool carry_pilot) {
  PatchWorld b;
  if (auto_patches) {
    b.world = build_auto_patch_world(std::move(scene), so, {}, &b.auto_stats, cancel, e.world_options(),
                                     carry_pilot ? &b.pilot_state : nullptr);
  } else {
    const LoadingPhase building;  // nothing to write yet: the first SIGINT/SIGTERM ends the process
    b.world = std::make_unique<World>(std::move(scene), e.world_options());
  }
  return b;
}

Camera make_render_camera(const Scene& scene, const RenderRequest& a, const RunSettings& e) {
  auto set = [&](const char* key) { return a.binding.given(key) || scene.settings.values.contains(key); };
  Camera cam;
  if (scene.has_camera) {
    cam = scene.camera;
  } else {
    const Framing framing = frame_scene_camera(scene.mesh, e.width, e.height);
    cam = framing.camera;
    static const char* kWhere[] = {"from +z",           "from -z", "from +x", "from -x", "inside, looking -z",
                                   "inside, looking +z"};
    if (framing.candidate > 0 && a.eye.empty())
      log::info(
          "camera: framed {} (the default view from +z sees mostly the back of surfaces: {} of {} test rays hit "
          "a front side here); set --eye/--target/--fov to choose",
          kWhere[framing.candidate], framing.front_hits, framing.hits);
  }
  return aim_camera(cam, a, e, set, scene.name);
}

Camera aim_camera(Camera cam, const RenderRequest& a, const RunSettings& e, const std::function<bool(const char*)>& set,
                  const std::string& name) {
  if (set("width")) cam.width = e.width;
  if (set("height")) cam.height = e.height;
  if (!a.eye.empty()) cam.eye = to_vec3(a.eye);
  if (!a.target.empty()) cam.target = to_vec3(a.target);
  if (!a.up.empty()) cam.up = to_vec3(a.up);
  if (set("fov")) cam.fov_y_deg = e.fov;
  // A camera the caller's eye/target/up placed is checked as options (UsageError, naming them);
  // one the scene placed as the scene's (scene/loader_util.h: check_scene_camera, Error naming it).
  if (a.eye.empty() && a.target.empty() && a.up.empty()) {
    check_scene_camera(cam, name, "camera");
    return cam;
  }
  const Vec3 forward = cam.target - cam.eye;
  if (!std::isfinite(length(forward)))
    usage_fail("camera: --eye/--target: target - eye is not finite as a 32-bit float (overflow)");
  if (!(length(forward) > 0)) usage_fail("camera: --eye and --target are the same point");
  if (!(length(cam.up) > 0) || !(length(cross(normalize(forward), normalize(cam.up))) >= 1e-4f))
    usage_fail("camera: --up must not be zero or parallel to the view direction");
  check_scene_camera(cam, name, "camera");  // the size and field of view the scene gave
  return cam;
}

BakeMesh write_solution_bake(const RadianceState& state, const std::string& path, float exposure, float scale) {
  BakeOptions bo;
  bo.exposure_stops = exposure;
  bo.metres_per_unit = scale;
  BakeMesh bake = make_bake_mesh(state, bo);
  write_bake(bake, path);
  log::info("wrote {} ({} materials, {} vertices, {} triangles: both sides of every patch)", path, bake.groups.size(),
            bake.vertex_count(), bake.triangle_count());
  if (bake.clipped_vertices > 0)
    log::info(
        "bake: {} of {} vertices exceed 1 after --exposure {} and are clipped in COLOR_0 (_RADIANCE keeps "
        "the HDR values)",
        bake.clipped_vertices, bake.vertex_count(), exposure);
  return bake;
}

SolutionImage render_solution(const World& world, const RadianceState& state, const Camera& camera,
                              const RunSettings& settings, bool preview, const std::vector<std::string>& aovs,
                              const ProgressOptions& progress, const ProgressObserver& observer,
                              std::atomic<bool>* cancel) {
  RunSettings e = settings;
  if (e.path()) usage_fail("method 'path' renders without a solution: render the scene instead");
  check_image_outputs(aovs, e, preview);
  const bool budgeted = !preview && e.spp == 0;
  if (!budgeted) e.spp = e.effective_spp(preview);
  ImagePassOptions ipo = image_pass_settings(e, budgeted);
  ipo.cancel = cancel;
  ipo.compute_variance = wants_variance(e, aovs) && ipo.gather;
  auto slot = std::make_shared<ImageProgressSlot>();
  attach_image_progress(ipo, slot);
  std::unique_ptr<ImagePass> smooth;
  if (!preview && !ipo.gather) smooth = std::make_unique<ImagePass>(world, camera, ipo);
  RawImage raw = image_of_state(world, state, camera, e, ipo, std::move(smooth), slot, preview, aovs, progress,
                                observer, cancel, false);
  FirstHitImages guides(world, camera, e);
  double guide_seconds = 0;
  if (e.denoise) guide_seconds = guides.render_all();
  return finish_image(std::move(raw), guides, e, aovs, guide_seconds, nullptr);
}

namespace {

// What the settings decide before the world is built: the effective settings (defaults < the
// scene's "render" block < the caller's), the camera and the --time deadline.
struct RunPlan {
  RunSettings e;
  bool path = false;
  bool budgeted_image = false;  // spp by image_noise or image_time
  bool scene_sets_max_spp = false;
  bool whole_budget = false;  // --time (or the scene's "time"): the deadline below
  Camera camera;
  SteadyClock::time_point deadline{};
  // Seconds left until the deadline (>= a millisecond, so that every phase still runs once); in a
  // job of several processes rank 0's (collective), so that every rank splits the budget alike.
  double seconds_left() const {
    return cluster::from_root(std::max(1e-3, std::chrono::duration<double>(deadline - SteadyClock::now()).count()));
  }
};

// Phase 1: settings, camera, deadline, and the checks that need them (memory, AOVs, methods).
RunPlan plan_run(const RenderRequest& a, const Scene& scene, SteadyClock::time_point start) {
  RunPlan p;
  p.e = a.settings;
  apply_scene_settings(p.e, scene.settings, a.binding);
  RunSettings& e = p.e;
  p.scene_sets_max_spp = scene.settings.values.contains("max_spp");
  const double time_budget = e.solver.time_seconds > 0 ? e.solver.time_seconds : 0.0;
  p.path = e.path();
  p.budgeted_image = !p.path && !a.preview && e.spp == 0;
  e.spp = p.budgeted_image ? kImagePassSpp : e.effective_spp(a.preview);
  p.camera = make_render_camera(scene, a, e);
  p.whole_budget = time_budget > 0;
  if (p.whole_budget)
    p.deadline = start + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(
                             std::max(0.0, time_budget - output_reserve_seconds(p.camera, a.output, a.aovs.size()))));
  check_memory(scene, p.camera, e);
  if (p.path && a.binding.given("rays")) log::warn("--rays is ignored by --method path (use --spp or --time)");
  if (p.path && a.no_image) usage_fail("--no-image: --method path has no patch solution to bake");
  check_image_outputs(a.aovs, e, a.preview);
  return p;
}

// The world with what its building decided for the solve.
struct BuiltWorld {
  std::unique_ptr<World> world;
  SolverOptions so;
  std::optional<RadianceState> pilot_state;  // the pilot's state carried over (auto_patches.h)
  bool auto_patches = false;
  AutoPatchStats auto_stats;
  size_t input_triangles = 0, materials = 0;  // of the scene as loaded (before the sky's)
  double guide_seconds = 0;                   // render_guides'
};

double solver_share(const RenderRequest& a, const RunSettings& e) {
  return a.no_image || a.preview ? kSolverShareAlone : e.image.gather ? kSolverShareGather : kSolverShareSmooth;
}

// The sky portals (docs/DESIGN.md §2.9): what the solver makes of them, and a warning where the
// camera sees the outside while they are the only openings to the sky.
void log_portals(const World& world, const Camera& camera) {
  log::info(
      "sky: {} portal{} of {:.3g} (scene units^2), {:.0f}% of the sky's solver rays through them, the sky's "
      "shooting weight x {:.3g}",
      world.portals().size(), world.portals().size() == 1 ? "" : "s", world.portals().total_area(),
      100.0 * world.portal_share(), world.sky_source_scale());
  if (world.portal_share() < 1) return;
  const PortalView v = portal_view(world, camera);
  if (v.sky_elsewhere + v.beyond > v.rays / 200)
    log::warn(
        "--portal: {:.1f}% of the camera's view is the sky seen other than through a portal, {:.1f}% surfaces "
        "beyond a portal; with the portals as the only openings to the sky the solver lights nothing outside "
        "them (their direct light is still exact per pixel): add the other openings as portals or keep "
        "ordinary sky rays with --portal-fallback 0.1",
        100.0 * v.sky_elsewhere / v.rays, 100.0 * v.beyond / v.rays);
}

// Phase 2: the sky enclosure, tessellation (--patches auto: with the pilot solve), BVH, tables;
// the solver's options (the pilot's scale: its share of a --time budget).
BuiltWorld build_run_world(const RenderRequest& a, const RunPlan& p, Scene scene, RunRecord& record,
                           std::atomic<bool>& cancel) {
  const RunSettings& e = p.e;
  BuiltWorld b;
  b.input_triangles = scene.mesh.triangle_count();
  if (add_sky_enclosure(scene, {p.camera.eye})) {
    const Rgb m = scene.environment->mean_radiance();
    log::info(
        "sky: {}{}, mean radiance {:.4g},{:.4g},{:.4g}, from an emitting enclosure around the scene and the camera",
        scene.sky_image ? fmt::format("image '{}'", scene.sky_image_name)
        : scene.sky     ? std::string("uniform")
                        : std::string("none"),
        scene.sun ? fmt::format(" and a sun of {:.3g} degrees", scene.sun->diameter_deg) : std::string(), m.r, m.g,
        m.b);
  }
  b.materials = scene.materials.size();
  log::info("scene {}: {} triangles, {} vertices, {} materials ({:.2f} s)", scene.name, b.input_triangles,
            scene.mesh.vertex_count(), b.materials, record.timings.load);
  b.so = p.path ? SolverOptions{} : e.solver_options();
  if (p.whole_budget && !p.path) b.so.time_seconds = solver_share(a, e) * p.seconds_left();  // the pilot's scale
  const auto t0 = SteadyClock::now();
  // --patches auto (solver/auto_patches.h); the path tracer does not use patches and takes the
  // mesh as it is.
  b.auto_patches = e.auto_patches && !p.path;
  PatchWorld built = build_patch_world(std::move(scene), e, b.auto_patches, b.so, &cancel, true);
  b.world = std::move(built.world);
  b.pilot_state = std::move(built.pilot_state);
  b.auto_stats = built.auto_stats;
  // Texture lookups pick their mip level for a footprint of one pixel of this camera.
  b.world->set_texture_spread(p.camera.fov_y_deg * kPi / 180.0f / static_cast<float>(p.camera.height));
  const World& world = *b.world;
  record.timings.world_build = seconds_since(t0);
  log::info("world: {} patches (tessellation, BVH and tables in {:.2f} s)", world.patch_count(),
            record.timings.world_build);
  if (world.duplicates_dropped() > 0)
    log::info("world: dropped {} triangles that repeat an earlier one (same positions and material)",
              world.duplicates_dropped());
  if (e.world_options().contacts.enabled) log_open_area(world.open_area().stats());
  if (!world.portals().empty()) log_portals(world, p.camera);
  return b;
}

// Phase 3: with denoise, the first-hit guides, inside the time budget, and the filter's time
// kept back from it, estimated from the guides' own (same pixels, same machine load).
void render_guides(const RenderRequest& a, RunPlan& p, FirstHitImages& guides, BuiltWorld& b) {
  if (!p.e.denoise || a.no_image) return;
  b.guide_seconds = guides.render_all();
  if (p.whole_budget)
    p.deadline -= std::chrono::duration_cast<SteadyClock::duration>(
        std::chrono::duration<double>(kFilterPerGuideSeconds * b.guide_seconds));
}

// Phase 4: the solver's share of what a --time budget has left after the world, the pilot and
// the guides. Ctrl-C during the pilot: a short solve that is not cancelled, so that the outputs
// still show the scene (the run is reported as interrupted).
void budget_solver(const RenderRequest& a, const RunPlan& p, BuiltWorld& b) {
  if (p.whole_budget && !p.path) b.so.time_seconds = solver_share(a, p.e) * p.seconds_left();
  if (b.auto_patches && b.auto_stats.interrupted) {
    b.so.rays = std::min<long long>(b.so.rays, kRaysAfterInterruptedPilot);
    b.so.time_seconds = 0;
  }
}

// Phase 5: what the stats record says about the scene and the settings.
void record_run(RunRecord& record, const RenderRequest& a, const RunPlan& p, const World& world, const BuiltWorld& b) {
  const Camera& camera = p.camera;
  record.scene = a.scene;
  record.method = p.e.method;
  record.output = a.no_image ? std::string() : a.output;
  size_t emissive = 0;
  for (size_t i = 0; i < world.patch_count(); ++i) emissive += world.material(i).is_emissive();
  record.scene_info = {{"triangles_input", b.input_triangles},
                       {"patches", world.patch_count()},
                       {"vertices", world.mesh().vertex_count()},
                       {"materials", b.materials},
                       {"emissive_patches", emissive}};
  record.options = settings_to_json(p.e);
  record.options.update({{"width", camera.width},
                         {"height", camera.height},
                         {"fov", camera.fov_y_deg},
                         {"rays", p.path ? nlohmann::json() : nlohmann::json(p.e.solver.rays)},
                         {"exposure", a.exposure},
                         {"tonemap", a.tonemap},
                         {"bake", a.bake.empty() ? nlohmann::json() : nlohmann::json(a.bake)},
                         {"eye", vec_json(camera.eye)},
                         {"target", vec_json(camera.target)},
                         {"up", vec_json(camera.up)}});
}

// Phase 6a: the reference path tracer (the image without a solution).
RawImage trace_paths(RenderResult& result, const RenderRequest& a, const RunPlan& p, std::atomic<bool>& cancel) {
  const World& world = *result.world;
  const RunSettings& e = p.e;
  RunRecord& record = result.record;
  PathTracerOptions pt;
  pt.film.spp = e.spp;
  pt.film.seed = e.seed;
  pt.film.threads = e.threads;
  pt.film.time_budget_seconds = 0;
  pt.film.deadline = p.deadline;
  pt.film.cancel = &cancel;
  pt.film.cancel_fill_spp = 1;  // interrupted in the first pass: still a complete image
  pt.film.compute_variance = wants_variance(e, a.aovs);
  PhaseProgress bar("path", a.progress, a.observer);
  pt.film.progress = [&bar](double f) { bar.update(f); };
  pt.film.on_pass = [&bar](double noise, long long) { bar.set_noise(noise, 0); };
  PathTracer tracer(world, pt);
  const auto t0 = SteadyClock::now();
  FilmResult film = tracer.render(p.camera);
  bar.finish();
  record.timings.image = seconds_since(t0);
  RawImage raw;
  raw.image = std::move(film.image);
  if (pt.film.compute_variance) {
    raw.variance = std::move(film.variance_of_mean);
    raw.stream_difference = std::move(film.stream_difference);
  }
  raw.record = ImagePassRecord{"path_tracer", film.seconds, film.samples, film.passes, film.cancelled || cancel};
  record.image = raw.record;
  record.interrupted = record.image->interrupted;
  log::info("path tracer: {} passes of {} spp, {} camera samples in {:.2f} s", film.passes, e.spp, film.samples,
            film.seconds);
  return raw;
}

// The image pass's options for a run: the settings', budgeted by image_noise / image_time or
// running to the --time deadline (max_spp a limit only if given), stopped by `cancel`.
ImagePassOptions run_image_pass_options(const RenderRequest& a, RunPlan& p, std::atomic<bool>& cancel) {
  ImagePassOptions ipo = image_pass_settings(p.e, p.budgeted_image);
  if (p.whole_budget) {
    ipo.deadline = p.deadline;
    ipo.time_budget_seconds = 0;
    ipo.target_noise = 0;
    if (!a.binding.given("max_spp") && !p.scene_sets_max_spp) ipo.passes = ImagePassOptions::kMaxSpp;
  }
  ipo.cancel = &cancel;  // interrupted: the compose finishes at 1 spp (image_pass.h)
  ipo.compute_variance = wants_variance(p.e, a.aovs) && ipo.gather;
  return ipo;
}

// Phase 6b: Metropolis iteration or plain shooting, then the image of the solution.
// The smooth image pass (--no-gather) accumulates the per-pixel glossy term over the solver's
// iterations, so it exists before the solve; the final gather reads only the final state and is
// made after it. --write-every composes from inside the loop (for the gather: a quick one-pass
// image).
// The bytes all ranks of the job sent since this rank's cluster::bytes_sent() was `mark`
// (collective).
double job_bytes_since(uint64_t mark) {
  double sent[1] = {static_cast<double>(cluster::bytes_sent() - mark)};
  cluster::sum_in_rank_order(sent);
  return sent[0];
}

RawImage solve_and_image(RenderResult& result, const RenderRequest& a, RunPlan& p, BuiltWorld& b,
                         std::atomic<bool>& cancel) {
  const World& world = *result.world;
  RunRecord& record = result.record;
  SolverStats stats;
  SolverCallbacks callbacks;
  PhaseProgress bar("solve", a.progress, a.observer);
  callbacks.on_progress = [&bar](double f) { bar.update(f); };
  callbacks.cancel = b.auto_patches && b.auto_stats.interrupted ? nullptr : &cancel;
  std::unique_ptr<ImagePass> pass, progressive;
  ImagePassOptions ipo = run_image_pass_options(a, p, cancel);
  auto slot = std::make_shared<ImageProgressSlot>();  // only for the final compose
  attach_image_progress(ipo, slot);
  if (!a.preview && !a.no_image) {
    if (!ipo.gather) pass = std::make_unique<ImagePass>(world, p.camera, ipo);
    if (ipo.gather && a.write_every > 0) {
      ImagePassOptions quick = ipo;
      quick.spp = 1;
      quick.passes = 1;
      quick.time_budget_seconds = quick.target_noise = 0;
      quick.progress = nullptr;
      progressive = std::make_unique<ImagePass>(world, p.camera, quick);
    }
    ImagePass* writer = pass ? pass.get() : progressive.get();
    auto last_write = SteadyClock::now();
    callbacks.on_iteration = [&, writer](const RadianceState& st, const IterationStats& it) {
      if (pass) pass->on_iteration(st, it);
      // In a job of several processes rank 0's clock decides for all (the compose is collective).
      if (writer && a.write_every > 0 &&
          cluster::from_root(seconds_since(last_write) >= a.write_every ? 1.0 : 0.0) > 0) {
        write_image(writer->compose(st), a.output, a.png);
        last_write = SteadyClock::now();
        log::verbose("progressive: wrote {} after iteration {}", a.output, it.index);
      }
    };
  }
  auto t0 = SteadyClock::now();
  const uint64_t sent_before_solve = cluster::bytes_sent();
  result.state.emplace(solve(world, b.so, &stats, callbacks, b.pilot_state ? &*b.pilot_state : nullptr));
  bar.finish();
  record.timings.solver = seconds_since(t0);
  record.interrupted = stats.interrupted || cancel;
  log::info("solver: {}, {} rays in {:.2f} s ({:.2f} Mrays/s), {} iterations, acceptance {:.3f}, b = {:.4g}",
            to_string(stats.method), stats.steps, stats.seconds, stats.rays_per_second * 1e-6, stats.iterations,
            stats.acceptance_rate, stats.b);
  record.solver = stats;
  if (cluster::distributed()) {
    // The ranks agree on whether the solve was interrupted (the image pass depends on it).
    record.interrupted = cluster::max_over_ranks(record.interrupted ? 1 : 0) != 0;
    log::info("cluster: {} ranks; the solve sent {:.4g} bytes per iteration (all ranks)", cluster::size(),
              job_bytes_since(sent_before_solve) / std::max(1, stats.iterations));
  }
  if (a.no_image) return {};
  t0 = SteadyClock::now();
  const uint64_t sent_before_image = cluster::bytes_sent();
  RawImage raw = image_of_state(world, *result.state, p.camera, p.e, ipo, std::move(pass), slot, a.preview, a.aovs,
                                a.progress, a.observer, &cancel, record.interrupted);
  record.timings.image = seconds_since(t0);
  if (cluster::distributed())
    log::info("cluster: the image pass sent {:.4g} bytes (all ranks)", job_bytes_since(sent_before_image));
  record.image = raw.record;
  record.interrupted = record.interrupted || raw.record.interrupted;
  return raw;
}

// Phase 7: the black-image check (of the image before the denoiser), the denoiser, the AOVs.
void finish_run_image(RenderResult& result, RawImage raw, FirstHitImages& guides, const RenderRequest& a,
                      const RunPlan& p, double guide_seconds) {
  bool black = !result.record.interrupted;
  for (const Rgb& px : raw.image.pixels) black = black && !(max_component(px) > 0);
  if (black) log::warn("the image is black: {}", diagnose_black_image(*result.world, p.camera));
  SolutionImage img = finish_image(std::move(raw), guides, p.e, a.aovs, guide_seconds, &result.record.denoise);
  result.image = std::move(img.image);
  result.layers = std::move(img.layers);
}

// Phase 8: the record's memory figure.
void finish_run(RenderResult& result, const RunPlan& p, const std::atomic<bool>& cancel,
                SteadyClock::time_point start) {
  const World& world = *result.world;
  RunRecord& record = result.record;
  record.interrupted = record.interrupted || cancel;
  // The solver's part as its containers were allocated (SolverStats::bytes_per_patch), or the
  // estimate when the solve did not run.
  record.memory = memory_footprint(world, p.path          ? 0
                                          : record.solver ? static_cast<double>(record.solver->bytes_per_patch)
                                                          : solver_bytes_per_patch(world));
  record.peak_rss_bytes = peak_rss_bytes();
  record.timings.total = seconds_since(start);
  result.settings = p.e;
  result.interrupted = record.interrupted;
}

}  // namespace

RenderResult run_render_job(const RenderRequest& a, Scene scene, SteadyClock::time_point start, double load_seconds) {
  RenderResult result;
  result.record.timings.load = load_seconds;
  std::atomic<bool> never{false};
  std::atomic<bool>& cancel = a.cancel ? *a.cancel : never;
  std::optional<LoadingPhase> planning;  // nothing to write yet (the camera's framing casts rays)
  planning.emplace();
  RunPlan plan = plan_run(a, scene, start);
  apply_sky_settings(scene, plan.e);  // --sun, --sky-rotate, --sky-scale (cli/light_options.h)
  check_scene_lighting(scene);
  planning.reset();
  result.camera = plan.camera;
  if (a.dry_run) {
    const RunSettings& e = plan.e;
    log::info("dry run: {} {}x{}, method {}, {} rays, {} s, {} spp, seed {}: options, outputs and scene are usable",
              scene.name, plan.camera.width, plan.camera.height, e.method, e.solver.rays, e.solver.time_seconds, e.spp,
              e.seed);
    result.settings = e;
    return result;
  }
  BuiltWorld built = build_run_world(a, plan, std::move(scene), result.record, cancel);
  result.world = std::move(built.world);
  FirstHitImages guides(*result.world, plan.camera, plan.e);
  render_guides(a, plan, guides, built);
  budget_solver(a, plan, built);
  record_run(result.record, a, plan, *result.world, built);
  RawImage raw = plan.path ? trace_paths(result, a, plan, cancel) : solve_and_image(result, a, plan, built, cancel);
  if (!a.no_image) finish_run_image(result, std::move(raw), guides, a, plan, built.guide_seconds);
  finish_run(result, plan, cancel, start);
  return result;
}

}  // namespace metrolux::cli
