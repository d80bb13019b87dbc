// `metrolux render [SCENE] -o OUT ...`: solve the scene and write an image (and optionally the
// stats JSON and a baked mesh). See add_render_command's option help for the reference.
#include "metrolux/cli/common.h"
#include "metrolux/cli/light_options.h"
#include "metrolux/cli/settings.h"
#include "metrolux/geometry/tessellate.h"
#include "metrolux/image/denoise.h"
#include "metrolux/image/image.h"
#include "metrolux/io/bake.h"
#include "metrolux/io/stats.h"
#include "metrolux/raycast/ray_counter.h"
#include "metrolux/render/aov.h"
#include "metrolux/render/framing.h"
#include "metrolux/render/image_pass.h"
#include "metrolux/render/patch_view.h"
#include "metrolux/render/path_tracer.h"
#include "metrolux/scene/lights.h"
#include "metrolux/scene/load.h"
#include "metrolux/scene/loader_util.h"
#include "metrolux/solver/auto_patches.h"
#include "metrolux/solver/solver.h"
#include "metrolux/util/interrupt.h"
#include "metrolux/util/log.h"
#include "metrolux/solver/solver_memory.h"
#include "metrolux/util/memory_budget.h"
#include "metrolux/util/progress.h"
#include "metrolux/util/version.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/ranges.h>
#include <memory>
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
// Camera samples per pixel of the first-hit guides (at most; fewer if --spp is lower).
constexpr int kGuideSpp = 4;
// The cross filter's time over the guides' (render_first_hit_guides at kGuideSpp): 1.7 at
// 320x240 and 256x256 (docs/DESIGN.md §8.7), 2 with a margin.
constexpr double kFilterPerGuideSeconds = 2.0;
double output_reserve_seconds(const Camera& camera, const std::string& output, size_t aovs) {
  const double per_pixel = lower_extension(output) == ".png" ? 0.5e-6 : 0.4e-6;
  const double pixels = static_cast<double>(camera.width) * static_cast<double>(camera.height);
  return 0.05 + per_pixel * pixels * static_cast<double>(1 + aovs);
}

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
  bool dry_run = false;
  float scale = 1.0f;               // --scale: metres per scene unit, for the bake
  bool no_image = false;            // --no-image: solve and bake only
  std::string sky;                  // --sky R,G,B
  std::vector<std::string> lights;  // --light ... (repeatable)
  std::vector<std::string> aovs;    // --aov albedo,normal,depth,direct,indirect,noisy,variance
  bool denoise = false;             // --denoise: filter the image before writing it
  std::string denoiser = "atrous";  // --denoiser (image/denoise.h)
  bool has_aov(const char* name) const { return std::find(aovs.begin(), aovs.end(), name) != aovs.end(); }
};

constexpr float kMaxExposureStops = 64;
constexpr Bound<float> kScaleRange{0, 1e6f, /*lo_open=*/true};

void validate_outputs(const RenderArgs& a) {
  if (a.no_image) {
    if (a.bake.empty()) usage_fail("--no-image writes only the bake: give --bake OUT.glb|.gltf|.ply");
    if (a.settings.path()) usage_fail("--no-image: --method path has no patch solution to bake");
    if (!a.aovs.empty()) usage_fail("--aov needs an image: it cannot be combined with --no-image");
  }
  for (const auto& name : a.aovs) {
    if (std::count(a.aovs.begin(), a.aovs.end(), name) > 1) usage_fail("--aov: '{}' given twice", name);
    if ((name == "direct" || name == "indirect") && (a.preview || a.settings.path()))
      usage_fail("--aov {}: the direct/indirect split comes from the image pass (not --preview or --method path)", name);
    if (name == "noisy" && !a.denoise) usage_fail("--aov noisy: the undenoised image is the output itself without --denoise");
    if (name == "variance" && (a.preview || (!a.settings.path() && !a.settings.image.gather)))
      usage_fail("--aov variance: the per-pixel variance comes from the final gather's or the path tracer's film "
                 "(not --preview or --no-gather)");
  }
  if (a.denoise) {
    try {
      make_denoiser(a.denoiser);
    } catch (const Error& e) {
      usage_fail("--denoiser: {}", e.what());
    }
  }
  const std::string ext = lower_extension(a.output);
  if (!a.no_image && ext != ".exr" && ext != ".pfm" && ext != ".png")
    usage_fail("-o/--output {}: unknown image extension '{}' (expected .exr, .pfm or .png)", a.output, ext);
  if (!a.no_image) require_writable_path(a.output, "-o/--output");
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

// A camera that --eye/--target/--up placed is checked as options (exit 2, naming them); one the
// scene placed as the scene's (scene/loader_util.h: check_scene_camera, exit 1, naming it).
void check_camera_placement(const Camera& cam, const RenderArgs& a, const std::string& scene_name) {
  if (a.eye.empty() && a.target.empty() && a.up.empty()) return check_scene_camera(cam, scene_name, "camera");
  const Vec3 forward = cam.target - cam.eye;
  if (!std::isfinite(length(forward)))
    usage_fail("camera: --eye/--target: target - eye is not finite as a 32-bit float (overflow)");
  if (!(length(forward) > 0)) usage_fail("camera: --eye and --target are the same point");
  if (!(length(cam.up) > 0) || !(length(cross(normalize(forward), normalize(cam.up))) >= 1e-4f))
    usage_fail("camera: --up must not be zero or parallel to the view direction");
  check_scene_camera(cam, scene_name, "camera");  // the size and field of view the scene gave
}

// Refuses (exit 2) an output that is an input: before loading the scene file itself, after
// loading also every file the loaders read (meshes, material libraries, buffers, textures).
void refuse_inputs_as_outputs(const RenderArgs& a) {
  const std::vector<std::string> scene = {a.scene};
  if (!a.no_image) {
    refuse_input_as_output(a.output, "-o/--output", scene);
    if (lower_extension(a.output) != ".exr")
      for (const auto& name : a.aovs) refuse_input_as_output(layer_path(a.output, name), "--aov " + name, scene);
  }
  if (!a.stats.empty()) refuse_input_as_output(a.stats, "--stats", scene);
  if (!a.bake.empty()) refuse_input_as_output(a.bake, "--bake", scene);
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
    const Framing framing = frame_scene_camera(scene.mesh, e.width, e.height);
    cam = framing.camera;
    static const char* kWhere[] = {"from +z", "from -z", "from +x", "from -x", "inside, looking -z", "inside, looking +z"};
    if (framing.candidate > 0 && a.eye.empty())
      log::info("camera: framed {} (the default view from +z sees mostly the back of surfaces: {} of {} test rays hit "
                "a front side here); set --eye/--target/--fov to choose", kWhere[framing.candidate],
                framing.front_hits, framing.hits);
  }
  if (!a.eye.empty()) cam.eye = to_vec3(a.eye);
  if (!a.target.empty()) cam.target = to_vec3(a.target);
  if (!a.up.empty()) cam.up = to_vec3(a.up);
  if (set("fov")) cam.fov_y_deg = e.fov;
  check_camera_placement(cam, a, scene.name);
  return cam;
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
  const auto glossy_patches = static_cast<size_t>(std::ceil(
      static_cast<double>(patches) * static_cast<double>(glossy_triangles) /
      static_cast<double>(std::max<size_t>(1, scene.mesh.triangle_count()))));
  const uint64_t patch_bytes =
      patches * static_cast<uint64_t>(std::ceil(solver_bytes_per_patch(patches, glossy_patches) + 100));
  if (!e.path() && !e.image.gather)
    image_bytes += glossy_patches * sizeof(Representative) * static_cast<uint64_t>(e.image.glossy_spp);
  require_memory(image_bytes + patch_bytes,
                 fmt::format("{}: a {}x{} image ({}) of about {} patches ({})", scene.name, camera.width,
                             camera.height, format_bytes(image_bytes), patches, format_bytes(patch_bytes)));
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
  refuse_inputs_as_outputs(a);
  if (!a.eye.empty() && !a.target.empty() && to_vec3(a.eye) == to_vec3(a.target))
    usage_fail("camera: --eye and --target are the same point");

  install_interrupt_handler();
  reset_interrupt_flag();
  std::atomic<bool>& cancel = interrupt_flag();
  RunRecord record;

  // --- Scene --------------------------------------------------------------------------------
  auto t0 = std::chrono::steady_clock::now();
  Scene scene;
  {
    const LoadingPhase loading;  // nothing to write yet: the first SIGINT/SIGTERM ends the process
    scene = load_scene(a.scene);
  }
  refuse_inputs_as_outputs(a);
  apply_light_options(scene, a.sky, a.lights);
  check_scene_lighting(scene);
  record.timings.load = seconds_since(t0);
  // Scene settings apply unless the command line set the same thing (cli/settings.h).
  RunSettings e = a.settings;
  apply_scene_settings(e, scene.settings, a.binding);
  const bool scene_sets_max_spp = scene.settings.values.contains("max_spp");
  // --time (or the scene's "time"): the deadline of the whole command, set below.
  const double time_budget = e.solver.time_seconds > 0 ? e.solver.time_seconds : 0.0;
  const bool path = e.path();
  const bool budgeted_image = !path && !a.preview && e.spp == 0;  // spp by image_noise or image_time
  e.spp = budgeted_image ? kImagePassSpp : e.effective_spp(a.preview);
  const Camera camera = make_camera(scene, a, e);
  const bool whole_budget = time_budget > 0;
  SteadyClock::time_point deadline =  // --denoise moves it earlier by the filter's time (below)
      whole_budget ? start + std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(
                                 std::max(0.0, time_budget - output_reserve_seconds(camera, a.output, a.aovs.size()))))
                   : SteadyClock::time_point{};
  // Seconds left until the deadline (>= a millisecond, so that every phase still runs once).
  auto seconds_left = [&] { return std::max(1e-3, std::chrono::duration<double>(deadline - SteadyClock::now()).count()); };
  check_memory(scene, camera, e);
  if (path && a.binding.given("rays")) log::warn("--rays is ignored by --method path (use --spp or --time)");
  if (path && a.no_image) usage_fail("--no-image: --method path has no patch solution to bake");
  for (const auto& name : a.aovs)
    if (path && (name == "direct" || name == "indirect"))
      usage_fail("--aov {}: the direct/indirect split comes from the image pass (not --method path)", name);
  if (a.dry_run) {
    log::info("dry run: {} {}x{}, method {}, {} rays, {} s, {} spp, seed {}: options, outputs and scene are usable",
              scene.name, camera.width, camera.height, e.method, e.solver.rays, e.solver.time_seconds, e.spp, e.seed);
    return 0;
  }

  const size_t input_triangles = scene.mesh.triangle_count();  // before the sky's
  if (add_sky_enclosure(scene, {camera.eye}))
    log::info("sky: uniform radiance {},{},{} from an emitting enclosure around the scene and the camera",
              scene.sky->r, scene.sky->g, scene.sky->b);
  const size_t materials = scene.materials.size();
  log::info("scene {}: {} triangles, {} vertices, {} materials ({:.2f} s)", scene.name, input_triangles,
            scene.mesh.vertex_count(), materials, record.timings.load);

  SolverOptions so = path ? SolverOptions{} : e.solver_options();
  const double solver_share = a.no_image || a.preview ? kSolverShareAlone
                              : e.image.gather        ? kSolverShareGather
                                                      : kSolverShareSmooth;
  if (whole_budget && !path) so.time_seconds = solver_share * seconds_left();  // the pilot's scale
  t0 = std::chrono::steady_clock::now();
  // --patches auto (solver/auto_patches.h); the path tracer does not use patches and takes the
  // mesh as it is.
  const bool auto_patches = e.auto_patches && !path;
  AutoPatchStats auto_stats;
  std::optional<RadianceState> pilot_state;  // the pilot's state carried over (auto_patches.h)
  const std::unique_ptr<World> world_ptr =
      auto_patches ? build_auto_patch_world(std::move(scene), so, {}, &auto_stats, &cancel, e.world_options(), &pilot_state)
                   : [&] {
                       const LoadingPhase building;  // nothing to write yet either
                       return std::make_unique<World>(std::move(scene), e.world_options());
                     }();
  // Texture lookups pick their mip level for a footprint of one pixel of this camera.
  world_ptr->set_texture_spread(camera.fov_y_deg * kPi / 180.0f / static_cast<float>(camera.height));
  const World& world = *world_ptr;
  record.timings.world_build = seconds_since(t0);
  // The first-hit guides, each rendered once for the denoiser and the layers.
  std::map<std::string, Image> guides;
  FilmOptions guide_film;
  guide_film.spp = e.spp > 0 ? std::min(e.spp, kGuideSpp) : kGuideSpp;
  guide_film.seed = e.seed;
  guide_film.threads = e.threads;
  auto guide = [&](const std::string& name) -> const Image& {
    auto it = guides.find(name);
    if (it != guides.end()) return it->second;
    const FirstHitAov kind = name == "albedo"   ? FirstHitAov::albedo
                             : name == "normal" ? FirstHitAov::normal
                             : name == "depth"  ? FirstHitAov::depth
                                                : FirstHitAov::emission;
    return guides.emplace(name, render_first_hit_aov(world, camera, kind, guide_film)).first->second;
  };
  // --denoise: the guides first, inside the time budget, and the filter's time kept back from
  // it, estimated from the guides' own (same pixels, same machine load).
  double guide_seconds = 0;
  if (a.denoise && !a.no_image) {
    t0 = std::chrono::steady_clock::now();
    FirstHitGuides g = render_first_hit_guides(world, camera, guide_film);
    guides.emplace("albedo", std::move(g.albedo));
    guides.emplace("normal", std::move(g.normal));
    guides.emplace("depth", std::move(g.depth));
    guides.emplace("emission", std::move(g.emission));
    guide_seconds = seconds_since(t0);
    if (whole_budget)
      deadline -= std::chrono::duration_cast<SteadyClock::duration>(
          std::chrono::duration<double>(kFilterPerGuideSeconds * guide_seconds));
  }
  // A time budget covers the pilot solve and the world build too.
  if (whole_budget && !path) so.time_seconds = solver_share * seconds_left();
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
  record.output = a.no_image ? std::string() : a.output;
  size_t emissive = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) emissive += world.material(p).is_emissive();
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
  progress_options.counter = [] { return total_rays_cast(); };
  Image image;
  std::optional<Image> direct_part;  // the image pass's Le + direct part, for --aov direct/indirect
  std::optional<RadianceState> state;
  // The film's per-pixel variance of its mean (for --denoise and --aov variance) and its noise.
  const bool wants_variance = a.denoise || a.has_aov("variance");
  std::optional<Image> variance, stream_difference;

  if (path) {
    // --- Reference path tracer ----------------------------------------------------------------
    PathTracerOptions pt;
    pt.film.spp = e.spp;
    pt.film.seed = e.seed;
    pt.film.threads = e.threads;
    pt.film.time_budget_seconds = 0;
    pt.film.deadline = deadline;
    pt.film.cancel = &cancel;
    pt.film.cancel_fill_spp = 1;  // interrupted in the first pass: still a complete image
    pt.film.compute_variance = wants_variance;
    ProgressBar bar("path", progress_options);
    pt.film.progress = [&bar](double f) { bar.update(f); };
    pt.film.on_pass = [&bar](double noise, long long) { bar.set_note(fmt::format("noise {:.4f}", noise)); };
    PathTracer tracer(world, pt);
    t0 = std::chrono::steady_clock::now();
    FilmResult film = tracer.render(camera);
    bar.finish();
    record.timings.image = seconds_since(t0);
    image = std::move(film.image);
    if (wants_variance) {
      variance = std::move(film.variance_of_mean);
      stream_difference = std::move(film.stream_difference);
    }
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
    // The smooth image pass (--no-gather) accumulates the per-pixel glossy term over the
    // solver's iterations, so it exists before the solve; the final gather reads only the
    // final state and is made after it. --write-every composes from inside the loop (for the
    // gather: a quick one-pass image).
    std::unique_ptr<ImagePass> pass, progressive;
    ImagePassOptions ipo = e.image_pass_options();
    if (budgeted_image) e.apply_image_budget(ipo);
    if (whole_budget) {  // the image pass runs to the deadline (max_spp a limit only if given)
      ipo.deadline = deadline;
      ipo.time_budget_seconds = 0;
      ipo.target_noise = 0;
      if (!a.binding.given("max_spp") && !scene_sets_max_spp) ipo.passes = ImagePassOptions::kMaxSpp;
    }
    ipo.cancel = &cancel;  // interrupted: the compose finishes at 1 spp (image_pass.h)
    ipo.compute_variance = wants_variance && ipo.gather;
    std::unique_ptr<ProgressBar> image_bar;  // only for the final compose
    ipo.progress = [&image_bar](double f) {
      if (image_bar) image_bar->update(f);
    };
    // The film's noise estimate (render/film.h film_noise), beside the target it stops at.
    ipo.on_pass = [&image_bar, target = ipo.target_noise](double noise, long long) {
      if (image_bar)
        image_bar->set_note(target > 0 ? fmt::format("noise {:.4f} of {:.4g}", noise, target) : fmt::format("noise {:.4f}", noise));
    };
    if (!a.preview && !a.no_image) {
      if (!ipo.gather) pass = std::make_unique<ImagePass>(world, camera, ipo);
      if (ipo.gather && a.write_every > 0) {
        ImagePassOptions quick = ipo;
        quick.spp = 1;
        quick.passes = 1;
        quick.time_budget_seconds = quick.target_noise = 0;
        quick.progress = nullptr;
        progressive = std::make_unique<ImagePass>(world, camera, quick);
      }
      ImagePass* writer = pass ? pass.get() : progressive.get();
      auto last_write = std::chrono::steady_clock::now();
      callbacks.on_iteration = [&, writer](const RadianceState& st, const IterationStats& it) {
        if (pass) pass->on_iteration(st, it);
        if (writer && a.write_every > 0 && seconds_since(last_write) >= a.write_every) {
          PngOptions png;
          png.exposure = a.exposure;
          png.tonemap = a.tonemap;
          write_image(writer->compose(st), a.output, png);
          last_write = std::chrono::steady_clock::now();
          log::verbose("progressive: wrote {} after iteration {}", a.output, it.index);
        }
      };
    }
    t0 = std::chrono::steady_clock::now();
    state.emplace(solve(world, so, &stats, callbacks, pilot_state ? &*pilot_state : nullptr));
    bar.finish();
    record.timings.solver = seconds_since(t0);
    record.interrupted = stats.interrupted || cancel;
    log::info("solver: {}, {} rays in {:.2f} s ({:.2f} Mrays/s), {} iterations, acceptance {:.3f}, b = {:.4g}",
              to_string(stats.method), stats.steps, stats.seconds, stats.rays_per_second * 1e-6, stats.iterations,
              stats.acceptance_rate, stats.b);
    record.solver = stats;

    t0 = std::chrono::steady_clock::now();
    if (!a.preview && !a.no_image && ipo.gather) {
      // Interrupted while solving: a quick image of what was solved (one pass; with the flag
      // still set the film renders it at 1 spp, film.h cancel_fill_spp). A first Ctrl-C during
      // the gather stops it the same way; a second signal ends the process (util/interrupt.h).
      if (record.interrupted) {
        ipo.passes = 1;
        ipo.time_budget_seconds = ipo.target_noise = 0;
        ipo.deadline = {};
      }
      ipo.cancel = &cancel;
      pass = std::make_unique<ImagePass>(world, camera, ipo);
    }
    if (pass) {
      image_bar = std::make_unique<ProgressBar>("image", progress_options);
      ImagePassStats ips;
      image = pass->compose(*state, &ips);
      // Only for the direct/indirect AOVs: cached by the smooth pass's compose; the final gather
      // renders it as a film of its own (its own samples, so `indirect` = image - direct is an
      // unbiased but noisy split there).
      if (std::find(a.aovs.begin(), a.aovs.end(), "direct") != a.aovs.end() ||
          std::find(a.aovs.begin(), a.aovs.end(), "indirect") != a.aovs.end())
        direct_part = std::move(ips.direct);
      if (ipo.compute_variance && !ips.variance_of_mean.pixels.empty()) {
        variance = std::move(ips.variance_of_mean);
        stream_difference = std::move(ips.stream_difference);
      }
      image_bar->finish();
      record.timings.image = seconds_since(t0);
      record.image = ImagePassRecord{"image_pass", ips.seconds, ips.primary_rays, std::max(1, ips.passes), ips.cancelled};
      record.interrupted = record.interrupted || ips.cancelled;
      const long long pixels = static_cast<long long>(camera.width) * camera.height;
      if (ipo.gather)
        log::info("image pass: final gather, {} spp ({} passes, {} gather rays each){}, in {:.2f} s",
                  ips.camera_samples / pixels, ips.passes, ipo.gather_rays,
                  ips.noise >= 0 ? fmt::format(", noise {:.4f}", ips.noise) : std::string(), record.timings.image);
      else
        log::info("image pass: smooth Ld_ind, {} spp, {} direct samples, {} glossy snapshots in {:.2f} s",
                  ips.camera_samples / pixels, ipo.direct_samples, ips.glossy_samples, record.timings.image);
    } else if (!a.no_image) {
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
  if (!a.no_image) {
    bool black = !record.interrupted;
    for (const Rgb& p : image.pixels) black = black && !(max_component(p) > 0);
    if (black) log::warn("the image is black: {}", diagnose_black_image(world, camera));
    std::optional<Image> noisy;  // the image before --denoise
    if (a.denoise) {
      DenoiseInput in;
      in.color = &image;
      in.variance = variance ? &*variance : nullptr;
      in.stream_difference = stream_difference ? &*stream_difference : nullptr;
      in.albedo = &guide("albedo");
      in.normal = &guide("normal");
      in.depth = &guide("depth");
      in.emission = &guide("emission");
      DenoiseOptions dopt;
      dopt.threads = e.threads;
      DenoiseResult dr = make_denoiser(a.denoiser, dopt)->denoise(in);
      // Both from the film's streams (image/denoise.h): the same estimate before and after.
      const double before = variance ? relative_noise_of(image, *variance) : -1.0;
      const double after = dr.variance.pixels.empty() ? -1.0 : relative_noise_of(dr.image, dr.variance);
      record.denoise = {{"method", dr.method},           {"guides", dr.guides},
                        {"iterations", dr.iterations},   {"seconds", dr.seconds},
                        {"guide_seconds", guide_seconds}, {"noise_before", before},
                        {"noise_after", after}};
      log::info("denoise: {} ({} passes; guides {}) in {:.2f} s (+{:.2f} s for the guides); noise estimate {} -> {}",
                dr.method, dr.iterations, fmt::join(dr.guides, ", "), dr.seconds, guide_seconds,
                before >= 0 ? fmt::format("{:.4f}", before) : std::string("n/a"),
                after >= 0 ? fmt::format("{:.4f}", after) : std::string("n/a"));
      noisy = std::move(image);
      image = std::move(dr.image);
    }
    std::vector<ImageLayer> layers;
    for (const std::string& name : a.aovs) {
      ImageLayer layer{name, {}};
      if (name == "albedo" || name == "normal" || name == "depth") {
        layer.image = guide(name);
      } else if (name == "noisy") {
        layer.image = *noisy;
      } else if (name == "variance") {
        if (!variance) usage_fail("--aov variance: this image pass kept no per-pixel variance");
        layer.image = *variance;
      } else {
        if (!direct_part) usage_fail("--aov {}: the direct/indirect split comes from the image pass", name);
        layer.image = *direct_part;
        const Image& total = noisy ? *noisy : image;  // the split of the unbiased image
        if (name == "indirect")
          for (size_t i = 0; i < total.pixels.size(); ++i) layer.image.pixels[i] = total.pixels[i] - direct_part->pixels[i];
      }
      layers.push_back(std::move(layer));
    }
    const long long rays = record.solver ? record.solver->steps : 0;
    const ImageMetadata metadata = {{"software", std::string("metrolux ") + kVersion},
                                    {"commandLine", command_line()},
                                    {"metrolux_scene", a.scene},
                                    {"metrolux_method", e.method},
                                    {"metrolux_seed", std::to_string(e.seed)},
                                    {"metrolux_spp", std::to_string(e.spp)},
                                    {"metrolux_rays", path ? std::string("none") : std::to_string(rays)},
                                    {"metrolux_seconds", fmt::format("{:.3f}", seconds_since(start))},
                                    {"metrolux_interrupted", record.interrupted ? "true" : "false"}};
    write_image(image, a.output, png, metadata, layers);
    log::info("wrote {} ({}x{}) at {:.2f} s", a.output, image.width, image.height, seconds_since(start));
  }
  if (!a.bake.empty()) {
    if (!state) {
      log::warn("--bake needs a patch solution: --method path has none, so {} is not written", a.bake);
    } else {
      t0 = std::chrono::steady_clock::now();
      BakeOptions bo;
      bo.exposure_stops = a.exposure;
      bo.metres_per_unit = a.scale;
      BakeMesh bake = make_bake_mesh(*state, bo);
      write_bake(bake, a.bake);
      record.timings.bake = seconds_since(t0);
      log::info("wrote {} ({} materials, {} vertices, {} triangles: both sides of every patch)", a.bake,
                bake.groups.size(), bake.vertex_count(), bake.triangle_count());
      if (bake.clipped_vertices > 0)
        log::info("bake: {} of {} vertices exceed 1 after --exposure {} and are clipped in COLOR_0 (_RADIANCE keeps "
                  "the HDR values)", bake.clipped_vertices, bake.vertex_count(), a.exposure);
    }
  }
  record.interrupted = record.interrupted || cancel;  // also a signal after the solver finished
  record.timings.total = seconds_since(start);
  // The solver's part as its containers were allocated (SolverStats::bytes_per_patch), or the
  // estimate when the solve did not run.
  record.memory = memory_footprint(world, path ? 0 : record.solver ? static_cast<double>(record.solver->bytes_per_patch) : solver_bytes_per_patch(world));
  record.peak_rss_bytes = peak_rss_bytes();
  log::verbose("memory: {:.0f} bytes per patch, {} in all (peak resident {})", record.memory->bytes_per_patch(),
               format_bytes(record.memory->total_bytes()), format_bytes(record.peak_rss_bytes));
  if (!a.stats.empty()) {
    write_stats(record, a.stats);
    log::info("wrote {}", a.stats);
  }
  if (record.interrupted) {
    log::warn("interrupted: the outputs hold the work done before the signal");
    return 128 + (interrupt_signal() > 0 ? interrupt_signal() : 2);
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
  sub->add_option("--scale", a.scale, "Metres per scene unit: the bake's positions are multiplied by this (glTF is in metres)")
      ->check(bound_validator(kScaleRange))
      ->capture_default_str();
  sub->add_option("--sky", a.sky,
                  "Uniform sky (environment) radiance R,G,B (or one grey value) lighting the scene from all around")
      ->check(NonEmpty);
  sub->add_option("--light", a.lights,
                  "Quad emitter CX,CY,CZ,E1X,E1Y,E1Z,E2X,E2Y,E2Z,R,G,B: corner, two edges, radiance; emits toward "
                  "E1 x E2 (repeatable)")
      ->allow_extra_args(false);
  sub->add_option("--aov", a.aovs,
                  "Extra outputs, comma-separated: albedo, normal, depth (first hit), direct, indirect (image "
                  "pass split), noisy (the image before --denoise), variance (per pixel, of the film's mean); EXR: "
                  "layers <name>.R/G/B; PFM/PNG: files OUT.<name>.<ext>")
      ->delimiter(',')
      ->check(CLI::IsMember({"albedo", "normal", "depth", "direct", "indirect", "noisy", "variance"}));
  sub->add_flag("--denoise", a.denoise,
                "Filter the image with an edge-aware denoiser guided by the albedo, normal and depth and the "
                "film's per-pixel variance before writing it (biased; --aov noisy keeps the unbiased image)");
  sub->add_option("--denoiser", a.denoiser,
                  "The --denoise method: atrous (built in) or oidn (Intel Open Image Denoise, where the build found it)")
      ->capture_default_str();
  sub->add_flag("--no-image", a.no_image, "Solve and write only the --bake (and --stats): no image pass, no image");
  sub->add_option("--write-every", a.write_every, "Rewrite the output image every this many seconds while solving")
      ->check(bound_validator(Bound<double>{0, SolverOptions::kMaxSeconds}))
      ->capture_default_str();
  sub->add_flag("--preview", a.preview,
                "Show the patch solution (Le + Ld, interpolated) instead of running the image pass");
  sub->add_flag("--dry-run", a.dry_run,
                "Check the options, the outputs (really creating a file there) and the scene, then stop "
                "without rendering");
  sub->footer("Exit codes: 0 done, 1 bad input or failure, 2 bad command line, 130 interrupted by Ctrl-C, 143 by "
              "SIGTERM (the outputs still hold the work done so far; a second signal ends at once, outputs "
              "untouched).\nNegative coordinates: write --eye=-1,2,3.");
  return {sub, [args] { return run_render(*args); }};
}

}  // namespace metrolux::cli
