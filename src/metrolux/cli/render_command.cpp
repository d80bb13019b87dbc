// `metrolux render [SCENE] -o OUT ...`: solve the scene and write an image (and optionally the
// stats JSON and a baked mesh). See add_render_command's option help for the reference.
#include "metrolux/cli/common.h"
#include "metrolux/cli/settings.h"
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

constexpr long long kRaysAfterInterruptedPilot = 20000;

struct RenderArgs {
  std::string scene = "cornell";
  std::string output = "metrolux.exr";
  RunSettings settings;      // the table's settings (cli/settings.h), as the command line gave them
  SettingsBinding binding;
  std::vector<float> eye, target, up;  // x,y,z or empty
  std::string stats, bake;
  bool quiet = false, verbose = false, force_progress = false;
  double write_every = 0;
  bool preview = false;
  float exposure = 0;
  bool tonemap = false;
};

constexpr float kMaxExposureStops = 64;

void validate_outputs(const RenderArgs& a) {
  const std::string ext = lower_extension(a.output);
  if (ext != ".exr" && ext != ".pfm" && ext != ".png")
    usage_fail("-o/--output {}: unknown image extension '{}' (expected .exr, .pfm or .png)", a.output, ext);
  require_writable_path(a.output, "-o/--output");
  if (!a.stats.empty()) {
    if (lower_extension(a.stats) != ".json") usage_fail("--stats {}: the stats file must end in .json", a.stats);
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

// The scene's camera (or a framing one) with the size and field of view the command line or the
// scene's render block set.
Camera make_camera(const Scene& scene, const RenderArgs& a, const RunSettings& e) {
  auto set = [&](const char* key) { return a.binding.given(key) || scene.settings.values.contains(key); };
  Camera cam;
  if (scene.has_camera) {
    cam = scene.camera;
    if (set("width")) cam.width = e.width;
    if (set("height")) cam.height = e.height;
  } else {
    cam = frame_camera(bounds_of(scene.mesh), e.width, e.height);
  }
  if (!a.eye.empty()) cam.eye = to_vec3(a.eye);
  if (!a.target.empty()) cam.target = to_vec3(a.target);
  if (!a.up.empty()) cam.up = to_vec3(a.up);
  if (set("fov")) cam.fov_y_deg = e.fov;
  Vec3 forward = cam.target - cam.eye;
  if (!(length(forward) > 0)) usage_fail("camera: --eye and --target are the same point");
  if (!(length(cam.up) > 0) || length(cross(normalize(forward), normalize(cam.up))) < 1e-4f)
    usage_fail("camera: --up must not be zero or parallel to the view direction");
  if (!Camera::kSizeRange.contains(cam.width) || !Camera::kSizeRange.contains(cam.height))
    usage_fail("{}: the scene's camera has an unusable size {}x{} (each must be in {})", scene.name, cam.width,
               cam.height, Camera::kSizeRange.text());
  if (!Camera::kFovRange.contains(cam.fov_y_deg))
    usage_fail("{}: the scene's camera has an unusable field of view {}", scene.name, cam.fov_y_deg);
  return cam;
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

int run_render(const RenderArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  if (a.quiet) log::set_level(log::Level::quiet);
  else if (a.verbose) log::set_level(log::Level::verbose);

  // --- Check everything the command line says before any long work --------------------------
  validate_outputs(a);
  if (!a.eye.empty() && !a.target.empty() && to_vec3(a.eye) == to_vec3(a.target))
    usage_fail("camera: --eye and --target are the same point");

  install_interrupt_handler();
  reset_interrupt_flag();
  std::atomic<bool>& cancel = interrupt_flag();
  RunRecord record;

  // --- Scene --------------------------------------------------------------------------------
  auto t0 = std::chrono::steady_clock::now();
  Scene scene = load_scene(a.scene);
  record.timings.load = seconds_since(t0);
  // Scene settings apply unless the command line set the same thing (cli/settings.h).
  RunSettings e = a.settings;
  apply_scene_settings(e, scene.settings, a.binding);
  const bool path = e.path();
  e.spp = e.effective_spp(a.preview);
  const Camera camera = make_camera(scene, a, e);
  if (path && a.binding.given("rays")) log::warn("--rays is ignored by --method path (use --spp or --time)");

  const size_t input_triangles = scene.mesh.triangle_count();
  const size_t materials = scene.materials.size();
  log::info("scene {}: {} triangles, {} vertices, {} materials ({:.2f} s)", scene.name, input_triangles,
            scene.mesh.vertex_count(), materials, record.timings.load);

  SolverOptions so = path ? SolverOptions{} : e.solver_options();
  t0 = std::chrono::steady_clock::now();
  // --patches auto (solver/auto_patches.h); the path tracer does not use patches and takes the
  // mesh as it is.
  const bool auto_patches = e.auto_patches && !path;
  AutoPatchStats auto_stats;
  const std::unique_ptr<World> world_ptr =
      auto_patches ? build_auto_patch_world(std::move(scene), so, {}, &auto_stats, &cancel, e.world_options())
                   : std::make_unique<World>(std::move(scene), e.world_options());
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
  if (world.duplicates_dropped() > 0)
    log::info("world: dropped {} triangles that repeat an earlier one (same positions and material)",
              world.duplicates_dropped());
  if (e.world_options().contacts.enabled) log_open_area(world.open_area().stats());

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
  record.options = settings_to_json(e);
  record.options.update({{"width", camera.width}, {"height", camera.height}, {"fov", camera.fov_y_deg},
                         {"rays", path ? nlohmann::json() : nlohmann::json(e.solver.rays)},
                         {"exposure", a.exposure}, {"tonemap", a.tonemap},
                         {"bake", a.bake.empty() ? nlohmann::json() : nlohmann::json(a.bake)},
                         {"eye", vec_json(camera.eye)}, {"target", vec_json(camera.target)}, {"up", vec_json(camera.up)}});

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
    pt.film.threads = e.threads;
    pt.film.time_budget_seconds = e.solver.time_seconds;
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
    ImagePassOptions ipo = e.image_pass_options();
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
      log::info("image pass: {} spp, {} direct samples, {} glossy samples in {:.2f} s", e.spp, e.image.direct_samples,
                ips.glossy_samples, record.timings.image);
    } else {
      log::info("preview: the patch solution Le + Ld with interpolated shading (no per-pixel direct light)");
      VertexRadiance radiance = vertex_radiance_of(*state);
      PatchViewOptions pv;
      pv.spp = e.spp;
      pv.seed = e.seed;
      pv.threads = e.threads;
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
  add_vec3_option(*sub, "--eye", a.eye, "Camera position x,y,z (default: the scene's camera, or framed)");
  add_vec3_option(*sub, "--target", a.target, "Camera look-at point x,y,z");
  add_vec3_option(*sub, "--up", a.up, "Camera up vector x,y,z");
  a.binding = bind_settings(*sub, a.settings, kRenderKeys);
  a.binding.option("rays")->excludes(a.binding.option("time_seconds"));
  sub->add_option("--stats", a.stats, "Write run statistics to this JSON file")->check(NonEmpty);
  sub->add_option("--bake", a.bake, "Write the patch solution as a vertex-coloured mesh (.ply, .gltf, .glb)")
      ->check(NonEmpty);
  sub->add_flag("-q,--quiet", a.quiet, "No log output and no progress bar (warnings and errors only)");
  sub->add_flag("-v,--verbose", a.verbose, "More log output");
  sub->add_flag("--progress", a.force_progress, "Show the progress bar even if stderr is not a terminal");
  sub->add_option("--exposure", a.exposure, "Exposure in stops for the PNG output and the bake colours")
      ->check(bound_validator(Bound<float>{-kMaxExposureStops, kMaxExposureStops}))
      ->capture_default_str();
  sub->add_flag("--tonemap", a.tonemap, "Reinhard tone mapping for the PNG output");
  sub->add_option("--write-every", a.write_every, "Rewrite the output image every this many seconds while solving")
      ->check(bound_validator(Bound<double>{0, SolverOptions::kMaxSeconds}))
      ->capture_default_str();
  sub->add_flag("--preview", a.preview,
                "Show the patch solution (Le + Ld, interpolated) instead of running the image pass");
  sub->footer("Exit codes: 0 done, 1 bad input or failure, 2 bad command line, 130 interrupted by Ctrl-C "
              "(the outputs still hold the work done so far).\nNegative coordinates: write --eye=-1,2,3.");
  return {sub, [args] { return run_render(*args); }};
}

}  // namespace metrolux::cli
