// `metrolux render [SCENE] -o OUT ...`: solve the scene and write an image (and optionally the
// stats JSON and a baked mesh). See add_render_command's option help for the reference.
#include "metrolux/cli/common.h"
#include "metrolux/geometry/tessellate.h"
#include "metrolux/image/image.h"
#include "metrolux/io/bake.h"
#include "metrolux/io/stats.h"
#include "metrolux/render/image_pass.h"
#include "metrolux/render/patch_view.h"
#include "metrolux/render/path_tracer.h"
#include "metrolux/scene/load.h"
#include "metrolux/solver/auto_patches.h"
#include "metrolux/solver/solver.h"
#include "metrolux/util/interrupt.h"
#include "metrolux/util/log.h"
#include "metrolux/util/progress.h"

#include <cmath>
#include <memory>
#include <optional>

namespace metrolux::cli {
namespace {

constexpr int kMaxImageSize = 16384;
constexpr int kMaxSpp = 1 << 20;
constexpr long long kRaysAfterInterruptedPilot = 20000;

struct RenderArgs {
  std::string scene = "cornell";
  std::string output = "metrolux.exr";
  int width = 512, height = 512;
  std::string eye, target, up;
  float fov = 40.0f;
  std::string patches = "auto";
  int threads = 0;
  uint64_t seed = 1;
  std::string method = "metropolis";
  long long rays = 1'000'000;
  double time_seconds = 0;
  int spp = 1;
  std::string stats, bake;
  bool quiet = false, verbose = false, force_progress = false;
  double large_step = 0.5, step_size = 0.1;
  int burn_in = -1, chains = SolverOptions{}.chains;
  int direct_samples = 1, glossy_spp = 4;
  double write_every = 0;
  bool preview = false, no_large_step_mis = false;
  float exposure = 0;
  bool tonemap = false;

  CLI::Option *o_width = nullptr, *o_height = nullptr, *o_fov = nullptr, *o_patches = nullptr,
              *o_seed = nullptr, *o_method = nullptr, *o_rays = nullptr, *o_time = nullptr,
              *o_spp = nullptr;
  bool given(const CLI::Option* o) const { return o && o->count() > 0; }
};

// The budget and sampling settings after scene settings and CLI overrides are merged.
struct Effective {
  std::string method;
  long long rays = 0;
  double time_seconds = 0;
  int spp = 1;
  uint64_t seed = 1;
  long long patches = kAutoPatches;  // kAutoPatches: automatic (solver/auto_patches.h)
};

// Rejects absurd values. `scene` is empty for the command line's own values, else the scene
// whose settings supplied them (named in the message).
void validate(const Effective& e, const RenderArgs& a, const std::string& scene) {
  auto name = [&](const char* option, const char* setting) {
    return scene.empty() ? std::string(option) : fmt::format("{}: scene setting '{}'", scene, setting);
  };
  if (e.method != "metropolis" && e.method != "shooting" && e.method != "path")
    usage_fail("{}: unknown method '{}' (expected metropolis, shooting or path)", name("--method", "method"), e.method);
  if (e.rays <= 0) usage_fail("{}: the ray count must be positive (got {})", name("--rays", "rays"), e.rays);
  if (!(e.time_seconds >= 0) || !std::isfinite(e.time_seconds))
    usage_fail("{}: the time budget must be a positive number of seconds (got {})", name("--time", "time"),
               e.time_seconds);
  if (e.spp < 1 || e.spp > kMaxSpp)
    usage_fail("{}: samples per pixel must be in [1, {}] (got {})", name("--spp", "spp"), kMaxSpp, e.spp);
  if ((e.patches < 0 && e.patches != kAutoPatches) || e.patches > kMaxPatches)
    usage_fail("{}: the patch count must be 'auto' or in [0, {}] (got {})", name("--patches", "patches"), kMaxPatches,
               e.patches);
  if (a.width < 1 || a.width > kMaxImageSize) usage_fail("--width must be in [1, {}] (got {})", kMaxImageSize, a.width);
  if (a.height < 1 || a.height > kMaxImageSize) usage_fail("--height must be in [1, {}] (got {})", kMaxImageSize, a.height);
  if (!(a.fov > 0 && a.fov < 180)) usage_fail("--fov must be in (0, 180) degrees (got {})", a.fov);
  if (a.threads < 0) usage_fail("--threads must be >= 0 (0: all cores; got {})", a.threads);
  if (a.chains < 1) usage_fail("--chains must be >= 1 (got {})", a.chains);
  if (!(a.large_step > 0 && a.large_step <= 1))
    usage_fail("--large-step must be a probability in (0, 1] (got {})", a.large_step);
  if (!(a.step_size > 0 && a.step_size <= 1)) usage_fail("--step-size must be in (0, 1] (got {})", a.step_size);
  if (a.direct_samples < 1 || a.direct_samples > 4096)
    usage_fail("--direct-samples must be in [1, 4096] (got {})", a.direct_samples);
  if (a.glossy_spp < 0 || a.glossy_spp > 1024) usage_fail("--glossy-spp must be in [0, 1024] (got {})", a.glossy_spp);
  if (!(a.write_every >= 0) || !std::isfinite(a.write_every))
    usage_fail("--write-every must be a non-negative number of seconds (got {})", a.write_every);
  if (a.burn_in < -1) usage_fail("--burn-in must be >= 0, or -1 for automatic (got {})", a.burn_in);
  if (!std::isfinite(a.exposure) || std::abs(a.exposure) > 64)
    usage_fail("--exposure must be a number of stops in [-64, 64] (got {})", a.exposure);
}

void validate_outputs(const RenderArgs& a) {
  const std::string ext = extension_of(a.output);
  if (ext != ".exr" && ext != ".pfm" && ext != ".png")
    usage_fail("-o/--output {}: unknown image extension '{}' (expected .exr, .pfm or .png)", a.output, ext);
  require_writable_path(a.output, "-o/--output");
  if (!a.stats.empty()) {
    if (extension_of(a.stats) != ".json") usage_fail("--stats {}: the stats file must end in .json", a.stats);
    require_writable_path(a.stats, "--stats");
  }
  if (!a.bake.empty()) {
    try {
      bake_format_of(a.bake);
    } catch (const Error& e) {
      usage_fail("--bake {}", e.what());
    }
    require_writable_path(a.bake, "--bake");
  }
}

Camera make_camera(const Scene& scene, const RenderArgs& a) {
  Camera cam;
  if (scene.has_camera) {
    cam = scene.camera;
    if (a.given(a.o_width)) cam.width = a.width;
    if (a.given(a.o_height)) cam.height = a.height;
  } else {
    cam = frame_camera(bounds_of(scene.mesh), a.width, a.height);
  }
  if (!a.eye.empty()) cam.eye = parse_vec3(a.eye, "--eye");
  if (!a.target.empty()) cam.target = parse_vec3(a.target, "--target");
  if (!a.up.empty()) cam.up = parse_vec3(a.up, "--up");
  if (a.given(a.o_fov)) cam.fov_y_deg = a.fov;
  Vec3 forward = cam.target - cam.eye;
  if (!(length(forward) > 0)) usage_fail("camera: --eye and --target are the same point");
  if (!(length(cam.up) > 0) || length(cross(normalize(forward), normalize(cam.up))) < 1e-4f)
    usage_fail("camera: --up must not be zero or parallel to the view direction");
  if (cam.width < 1 || cam.width > kMaxImageSize || cam.height < 1 || cam.height > kMaxImageSize)
    usage_fail("{}: the scene's camera has an unusable size {}x{}", scene.name, cam.width, cam.height);
  if (!(cam.fov_y_deg > 0 && cam.fov_y_deg < 180))
    usage_fail("{}: the scene's camera has an unusable field of view {}", scene.name, cam.fov_y_deg);
  return cam;
}

nlohmann::json vec_json(Vec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }

int run_render(const RenderArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  if (a.quiet) log::set_level(log::Level::quiet);
  else if (a.verbose) log::set_level(log::Level::verbose);

  // --- Check everything the command line says before any long work --------------------------
  Effective e{a.method, a.rays, a.time_seconds, a.spp, a.seed, parse_patches(a.patches, "--patches")};
  validate(e, a, "");
  if (a.given(a.o_time) && !(a.time_seconds > 0)) usage_fail("--time must be positive (got {})", a.time_seconds);
  validate_outputs(a);
  if (!a.eye.empty()) parse_vec3(a.eye, "--eye");
  if (!a.target.empty()) parse_vec3(a.target, "--target");
  if (!a.up.empty()) parse_vec3(a.up, "--up");
  if (!a.eye.empty() && !a.target.empty() && parse_vec3(a.eye, "--eye") == parse_vec3(a.target, "--target"))
    usage_fail("camera: --eye and --target are the same point");

  install_interrupt_handler();
  reset_interrupt_flag();
  std::atomic<bool>& cancel = interrupt_flag();
  RunRecord record;

  // --- Scene --------------------------------------------------------------------------------
  auto t0 = std::chrono::steady_clock::now();
  Scene scene = load_scene(a.scene);
  record.timings.load = seconds_since(t0);
  // Scene settings apply unless the command line set the same thing.
  const SceneSettings& s = scene.settings;
  if (s.method && !a.given(a.o_method)) e.method = *s.method;
  if (!a.given(a.o_rays) && !a.given(a.o_time)) {
    if (s.rays) e.rays = *s.rays;
    if (s.time_seconds) e.time_seconds = *s.time_seconds;
  }
  if (s.spp && !a.given(a.o_spp)) e.spp = *s.spp;
  if (s.seed && !a.given(a.o_seed)) e.seed = *s.seed;
  if (s.patches && !a.given(a.o_patches)) e.patches = *s.patches;
  const bool path = e.method == "path";
  if (!a.given(a.o_spp) && !s.spp) e.spp = path ? 16 : (a.preview ? 1 : 8);
  validate(e, a, scene.name);
  const Camera camera = make_camera(scene, a);
  if (path && a.given(a.o_rays)) log::warn("--rays is ignored by --method path (use --spp or --time)");

  const size_t input_triangles = scene.mesh.triangle_count();
  const size_t materials = scene.materials.size();
  log::info("scene {}: {} triangles, {} vertices, {} materials ({:.2f} s)", scene.name, input_triangles,
            scene.mesh.vertex_count(), materials, record.timings.load);

  SolverOptions so;
  if (!path) {
    so.method = parse_solver_method(e.method);
    so.rays = e.rays;
    so.time_seconds = e.time_seconds;
    so.seed = e.seed;
    so.chains = a.chains;
    so.threads = a.threads;
    so.large_step_probability = a.large_step;
    so.small_step_size = a.step_size;
    so.burn_in_iterations = a.burn_in;
    so.large_step_mis = !a.no_large_step_mis;
  }

  t0 = std::chrono::steady_clock::now();
  WorldOptions world_options;
  // The path tracer does not use patches: it takes the mesh as it is under --patches auto.
  world_options.tessellation.target_patches = std::max(e.patches, 0LL);
  const bool auto_patches = e.patches == kAutoPatches && !path;
  AutoPatchStats auto_stats;
  const std::unique_ptr<World> world_ptr =
      auto_patches ? build_auto_patch_world(std::move(scene), so, {}, &auto_stats, &cancel)
                   : std::make_unique<World>(std::move(scene), world_options);
  const World& world = *world_ptr;
  record.timings.world_build = seconds_since(t0);
  // A time budget covers the pilot solve too.
  if (auto_patches && so.time_seconds > 0)
    so.time_seconds = std::max(0.05 * so.time_seconds, so.time_seconds - auto_stats.pilot_seconds);
  // Ctrl-C during the pilot: a short solve that is not cancelled, so that the outputs still
  // show the scene (the run is reported as interrupted).
  const bool interrupted_in_pilot = auto_patches && auto_stats.interrupted;
  if (interrupted_in_pilot) {
    so.rays = std::min<long long>(so.rays, kRaysAfterInterruptedPilot);
    so.time_seconds = 0;
  }
  log::info("world: {} patches (tessellation, BVH and tables in {:.2f} s)", world.patch_count(),
            record.timings.world_build);

  record.scene = a.scene;
  record.method = e.method;
  record.output = a.output;
  size_t emissive = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) emissive += world.material(p).is_emissive();
  // Every method would give a black image: say so instead (the solver checks this too).
  if (emissive == 0)
    fail("{}: the scene has no emitter (no material with emission): nothing to render", a.scene);
  record.scene_info = {{"triangles_input", input_triangles}, {"patches", world.patch_count()},
                       {"vertices", world.mesh().vertex_count()}, {"materials", materials},
                       {"emissive_patches", emissive}};
  record.options = {{"width", camera.width},   {"height", camera.height},   {"spp", e.spp},
                    {"seed", e.seed},          {"threads", a.threads},      {"rays", path ? nlohmann::json() : nlohmann::json(e.rays)},
                    {"time_seconds", e.time_seconds},
                    {"patches", e.patches == kAutoPatches ? nlohmann::json("auto") : nlohmann::json(e.patches)}, {"chains", a.chains},
                    {"large_step_probability", a.large_step}, {"step_size", a.step_size},
                    {"burn_in", a.burn_in},    {"exposure", a.exposure},    {"tonemap", a.tonemap},
                    {"bake", a.bake.empty() ? nlohmann::json() : nlohmann::json(a.bake)},
                    {"eye", vec_json(camera.eye)}, {"target", vec_json(camera.target)},
                    {"up", vec_json(camera.up)}, {"fov", camera.fov_y_deg}};

  ProgressOptions progress_options;
  progress_options.enabled = !a.quiet;
  progress_options.force = a.force_progress;
  Image image;
  std::optional<RadianceState> state;

  if (path) {
    // --- Reference path tracer ----------------------------------------------------------------
    PathTracerOptions pt;
    pt.film.spp = e.spp;
    pt.film.seed = e.seed;
    pt.film.threads = a.threads;
    pt.film.time_budget_seconds = e.time_seconds;
    pt.film.cancel = &cancel;
    ProgressBar bar("path", progress_options);
    pt.film.progress = [&bar](double f) { bar.update(f); };
    PathTracer tracer(world, pt);
    t0 = std::chrono::steady_clock::now();
    FilmResult film = tracer.render(camera);
    bar.finish();
    record.timings.image = seconds_since(t0);
    image = std::move(film.image);
    record.image = ImagePassRecord{"path_tracer", film.seconds, film.samples, film.passes, film.cancelled || cancel};
    record.interrupted = record.image->interrupted;
    log::info("path tracer: {} passes of {} spp, {} camera samples in {:.2f} s", film.passes, e.spp, film.samples,
              film.seconds);
  } else {
    // --- Metropolis iteration or plain shooting ----------------------------------------------
    SolverStats stats;
    SolverCallbacks callbacks;
    ProgressBar bar("solve", progress_options);
    callbacks.on_progress = [&bar](double f) { bar.update(f); };
    callbacks.cancel = interrupted_in_pilot ? nullptr : &cancel;
    // The image pass (ALGORITHM.md §6) accumulates the per-pixel glossy term over the solver's
    // iterations, so it exists before the solve; --write-every composes from inside the loop.
    std::unique_ptr<ImagePass> pass;
    ImagePassOptions ipo;
    ipo.spp = e.spp;
    ipo.direct_samples = a.direct_samples;
    ipo.glossy_spp = a.glossy_spp;
    ipo.seed = e.seed;
    ipo.threads = a.threads;
    std::unique_ptr<ProgressBar> image_bar;  // only for the final compose
    ipo.progress = [&image_bar](double f) {
      if (image_bar) image_bar->update(f);
    };
    if (!a.preview) {
      pass = std::make_unique<ImagePass>(world, camera, ipo);
      auto accumulate = pass->iteration_callback();
      auto last_write = std::chrono::steady_clock::now();
      callbacks.on_iteration = [&, accumulate](const RadianceState& st, const IterationStats& it) {
        accumulate(st, it);
        if (a.write_every > 0 && seconds_since(last_write) >= a.write_every) {
          PngOptions png;
          png.exposure = a.exposure;
          png.tonemap = a.tonemap;
          write_image(pass->compose(st), a.output, png);
          last_write = std::chrono::steady_clock::now();
          log::verbose("progressive: wrote {} after iteration {}", a.output, it.index);
        }
      };
    }
    t0 = std::chrono::steady_clock::now();
    state.emplace(solve(world, so, &stats, callbacks));
    bar.finish();
    record.timings.solver = seconds_since(t0);
    record.interrupted = stats.interrupted || cancel;
    log::info("solver: {}, {} rays in {:.2f} s ({:.2f} Mrays/s), {} iterations, acceptance {:.3f}, b = {:.4g}",
              to_string(stats.method), stats.steps, stats.seconds, stats.rays_per_second * 1e-6, stats.iterations,
              stats.acceptance_rate, stats.b);
    record.solver = stats;

    t0 = std::chrono::steady_clock::now();
    if (pass) {
      image_bar = std::make_unique<ProgressBar>("image", progress_options);
      ImagePassStats ips;
      image = pass->compose(*state, &ips);
      image_bar->finish();
      record.timings.image = seconds_since(t0);
      record.image = ImagePassRecord{"image_pass", ips.seconds, ips.primary_rays, 1, ips.cancelled};
      log::info("image pass: {} spp, {} direct samples, {} glossy samples in {:.2f} s", e.spp, a.direct_samples,
                ips.glossy_samples, record.timings.image);
    } else {
      log::info("preview: the patch solution Le + Ld with interpolated shading (no per-pixel direct light)");
      VertexRadiance radiance = vertex_radiance_of(*state);
      PatchViewOptions pv;
      pv.spp = e.spp;
      pv.seed = e.seed;
      pv.threads = a.threads;
      PatchViewStats pv_stats;
      image = render_patch_view(world, camera, *state, radiance, pv, &pv_stats);
      record.timings.image = seconds_since(t0);
      record.image = ImagePassRecord{"patch_preview", pv_stats.seconds, pv_stats.rays, 1, pv_stats.interrupted};
    }
  }

  // --- Outputs: image, bake, stats (also after an interrupt) ---------------------------------
  PngOptions png;
  png.exposure = a.exposure;
  png.tonemap = a.tonemap;
  write_image(image, a.output, png);
  log::info("wrote {} ({}x{})", a.output, image.width, image.height);
  if (!a.bake.empty()) {
    if (!state) {
      log::warn("--bake needs a patch solution: --method path has none, so {} is not written", a.bake);
    } else {
      t0 = std::chrono::steady_clock::now();
      BakeOptions bo;
      bo.exposure_stops = a.exposure;
      BakeMesh bake = make_bake_mesh(*state, bo);
      write_bake(bake, a.bake);
      record.timings.bake = seconds_since(t0);
      log::info("wrote {} ({} vertices, {} faces: {} front, {} back, {} unlit)", a.bake, bake.positions.size(),
                bake.triangles.size(), bake.front_faces, bake.back_faces, bake.dark_faces);
    }
  }
  record.timings.total = seconds_since(start);
  if (!a.stats.empty()) {
    write_stats(record, a.stats);
    log::info("wrote {}", a.stats);
  }
  if (record.interrupted) {
    log::warn("interrupted: the outputs hold the work done before Ctrl-C");
    return 130;
  }
  return 0;
}

}  // namespace

Command add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  RenderArgs& a = *args;
  CLI::App* sub = app.add_subcommand("render", "Solve a scene and write an image (and optionally stats and a bake)");
  sub->add_option("scene", a.scene,
                  "Built-in scene name, mesh file (.obj .ply .gltf .glb) or JSON scene (.json)")
      ->capture_default_str();
  sub->add_option("-o,--output", a.output, "Output image; format by extension: .exr, .pfm (linear) or .png (sRGB)")
      ->capture_default_str();
  a.o_width = sub->add_option("--width", a.width, "Image width in pixels (1..16384)")->capture_default_str();
  a.o_height = sub->add_option("--height", a.height, "Image height in pixels (1..16384)")->capture_default_str();
  sub->add_option("--eye", a.eye, "Camera position x,y,z (default: the scene's camera, or framed)");
  sub->add_option("--target", a.target, "Camera look-at point x,y,z");
  sub->add_option("--up", a.up, "Camera up vector x,y,z");
  a.o_fov = sub->add_option("--fov", a.fov, "Vertical field of view in degrees, (0, 180)")->capture_default_str();
  a.o_patches = sub->add_option("--patches", a.patches,
                                "auto: patch size from the scene and the budget, refined where a pilot solve shows "
                                "contrast; N: tessellate to about N patches; 0: the mesh's triangles as they are")
                    ->capture_default_str();
  sub->add_option("--threads", a.threads, "Worker threads (0: all cores)")->capture_default_str();
  a.o_seed = sub->add_option("--seed", a.seed, "Random seed (results depend on seed and chain count only)")
                 ->capture_default_str();
  a.o_method = sub->add_option("--method", a.method,
                               "metropolis (Metropolis iteration), shooting (plain stochastic shooting) or path "
                               "(reference path tracer)")
                   ->capture_default_str();
  a.o_rays = sub->add_option("--rays", a.rays, "Solver budget in transfer rays")->capture_default_str();
  a.o_time = sub->add_option("--time", a.time_seconds, "Solver (or path tracer) budget in seconds instead of rays");
  a.o_rays->excludes(a.o_time);
  a.o_spp = sub->add_option("--spp", a.spp,
                            "Camera samples per pixel (default: 8 for the image pass, 16 for --method path, 1 for --preview)");
  sub->add_option("--stats", a.stats, "Write run statistics to this JSON file");
  sub->add_option("--bake", a.bake, "Write the patch solution as a vertex-coloured mesh (.ply, .gltf, .glb)");
  sub->add_flag("-q,--quiet", a.quiet, "No log output and no progress bar (warnings and errors only)");
  sub->add_flag("-v,--verbose", a.verbose, "More log output");
  sub->add_flag("--progress", a.force_progress, "Show the progress bar even if stderr is not a terminal");
  sub->add_option("--large-step", a.large_step, "Metropolis large-step probability, (0, 1]")->capture_default_str();
  sub->add_option("--step-size", a.step_size, "Edge of the small-step perturbation box, (0, 1]")->capture_default_str();
  sub->add_option("--burn-in", a.burn_in, "Burn-in iterations whose averages are discarded (-1: automatic)")
      ->capture_default_str();
  sub->add_option("--chains", a.chains, "Independent Metropolis chains")->capture_default_str();
  sub->add_option("--exposure", a.exposure, "Exposure in stops for the PNG output and the bake colours")
      ->capture_default_str();
  sub->add_flag("--tonemap", a.tonemap, "Reinhard tone mapping for the PNG output");
  sub->add_option("--direct-samples", a.direct_samples,
                  "Emitter + BRDF sample pairs (MIS) per camera sample for the direct light")
      ->capture_default_str();
  sub->add_option("--glossy-spp", a.glossy_spp,
                  "Fixed samples per pixel for the per-pixel glossy indirect term (0: none)")
      ->capture_default_str();
  sub->add_option("--write-every", a.write_every, "Rewrite the output image every this many seconds while solving")
      ->capture_default_str();
  sub->add_flag("--preview", a.preview,
                "Show the patch solution (Le + Ld, interpolated) instead of running the image pass");
  sub->add_flag("--no-large-step-mis", a.no_large_step_mis,
                "Deposit the paper's plain b F / I instead of combining large steps by MIS");
  sub->footer("Exit codes: 0 done, 1 bad input or failure, 2 bad command line, 130 interrupted by Ctrl-C "
              "(the outputs still hold the work done so far).\nNegative coordinates: write --eye=-1,2,3.");
  return {sub, [args] { return run_render(*args); }};
}

}  // namespace metrolux::cli
