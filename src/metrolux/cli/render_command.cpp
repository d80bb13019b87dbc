// `metrolux render [SCENE] -o OUT ...`: solve the scene and write an image (and optionally the
// stats JSON and a baked mesh). See add_render_command's option help for the reference.
#include "metrolux/cli/common.h"
#include "metrolux/cli/light_options.h"
#include "metrolux/cli/render_run.h"
#include "metrolux/cli/settings.h"
#include "metrolux/image/image.h"
#include "metrolux/io/bake.h"
#include "metrolux/io/stats.h"
#include "metrolux/raycast/ray_counter.h"
#include "metrolux/scene/load.h"
#include "metrolux/util/interrupt.h"
#include "metrolux/util/log.h"
#include "metrolux/util/memory_budget.h"
#include "metrolux/util/progress.h"
#include "metrolux/util/version.h"

#include <algorithm>
#include <memory>

namespace metrolux::cli {
namespace {

struct RenderArgs {
  // The options run_render_job takes (cli/render_run.h), bound by the command line directly.
  RenderRequest request = [] {
    RenderRequest r;
    r.scene = "cornell";
    r.output = "metrolux.exr";
    return r;
  }();
  std::string stats;
  bool quiet = false, verbose = false, force_progress = false;
  float scale = 1.0f;               // --scale: metres per scene unit, for the bake
  std::string sky;                  // --sky R,G,B
  std::vector<std::string> lights;  // --light ... (repeatable)
};

void validate_outputs(const RenderArgs& a) {
  if (a.request.no_image) {
    if (a.request.bake.empty()) usage_fail("--no-image writes only the bake: give --bake OUT.glb|.gltf|.ply");
    if (a.request.settings.path()) usage_fail("--no-image: --method path has no patch solution to bake");
    if (!a.request.aovs.empty()) usage_fail("--aov needs an image: it cannot be combined with --no-image");
  }
  for (const auto& name : a.request.aovs)
    if (std::count(a.request.aovs.begin(), a.request.aovs.end(), name) > 1) usage_fail("--aov: '{}' given twice", name);
  check_image_outputs(a.request.aovs, a.request.settings,
                      a.request.preview);  // the command line's settings (render_run.h)
  const std::string ext = lower_extension(a.request.output);
  if (!a.request.no_image && ext != ".exr" && ext != ".pfm" && ext != ".png")
    usage_fail("-o/--output {}: unknown image extension '{}' (expected .exr, .pfm or .png)", a.request.output, ext);
  if (!a.request.no_image) require_writable_path(a.request.output, "-o/--output");
  if (!a.stats.empty()) {
    if (lower_extension(a.stats) != ".json") usage_fail("--stats {}: the stats file must end in .json", a.stats);
    require_writable_path(a.stats, "--stats");
  }
  if (!a.request.bake.empty()) {
    try {
      bake_format_of(a.request.bake);
    } catch (const Error& e) {
      usage_fail("--bake {}", e.what());
    }
    require_writable_path(a.request.bake, "--bake");
  }
}

// Refuses (exit 2) an output that is an input: before loading the scene file itself, after
// loading also every file the loaders read (meshes, material libraries, buffers, textures).
void refuse_inputs_as_outputs(const RenderArgs& a) {
  const std::vector<std::string> scene = {a.request.scene};
  if (!a.request.no_image) {
    refuse_input_as_output(a.request.output, "-o/--output", scene);
    if (lower_extension(a.request.output) != ".exr")
      for (const auto& name : a.request.aovs)
        refuse_input_as_output(layer_path(a.request.output, name), "--aov " + name, scene);
  }
  if (!a.stats.empty()) refuse_input_as_output(a.stats, "--stats", scene);
  if (!a.request.bake.empty()) refuse_input_as_output(a.request.bake, "--bake", scene);
}

RenderRequest make_request(const RenderArgs& a, const ProgressOptions& progress, std::atomic<bool>* cancel) {
  RenderRequest r = a.request;  // as the command line bound it
  r.png.exposure = r.exposure;  // the --write-every images as the output image
  r.png.tonemap = r.tonemap;
  r.progress = progress;
  r.cancel = cancel;
  return r;
}

int run_render(const RenderArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  if (a.quiet)
    log::set_level(log::Level::quiet);
  else if (a.verbose)
    log::set_level(log::Level::verbose);

  // --- Check everything the command line says before any long work --------------------------
  validate_outputs(a);
  refuse_inputs_as_outputs(a);
  if (!a.request.eye.empty() && !a.request.target.empty() && to_vec3(a.request.eye) == to_vec3(a.request.target))
    usage_fail("camera: --eye and --target are the same point");

  install_interrupt_handler();
  reset_interrupt_flag();
  std::atomic<bool>& cancel = interrupt_flag();

  // --- Scene --------------------------------------------------------------------------------
  auto t0 = std::chrono::steady_clock::now();
  Scene scene;
  {
    const LoadingPhase loading;  // nothing to write yet: the first SIGINT/SIGTERM ends the process
    scene = load_scene(a.request.scene);
    refuse_inputs_as_outputs(a);
    apply_light_options(scene, a.sky, a.lights);
  }
  const double load_seconds = seconds_since(t0);

  // --- Settings, camera, world, solve, image (cli/render_run.h) -------------------------------
  ProgressOptions progress_options;
  progress_options.enabled = !a.quiet;
  progress_options.force = a.force_progress;
  progress_options.counter = [] { return total_rays_cast(); };
  RenderResult run = run_render_job(make_request(a, progress_options, &cancel), std::move(scene), start, load_seconds);
  if (a.request.dry_run) return 0;
  RunRecord& record = run.record;
  const RunSettings& e = run.settings;
  const bool path = e.path();

  // --- Outputs: image, bake, stats (also after an interrupt) ---------------------------------
  PngOptions png;
  png.exposure = a.request.exposure;
  png.tonemap = a.request.tonemap;
  if (!a.request.no_image) {
    const long long rays = record.solver ? record.solver->steps : 0;
    const ImageMetadata metadata = {{"software", std::string("metrolux ") + kVersion},
                                    {"commandLine", command_line()},
                                    {"metrolux_scene", a.request.scene},
                                    {"metrolux_method", e.method},
                                    {"metrolux_seed", std::to_string(e.seed)},
                                    {"metrolux_spp", std::to_string(e.spp)},
                                    {"metrolux_rays", path ? std::string("none") : std::to_string(rays)},
                                    {"metrolux_seconds", fmt::format("{:.3f}", seconds_since(start))},
                                    {"metrolux_interrupted", record.interrupted ? "true" : "false"}};
    write_image(run.image, a.request.output, png, metadata, run.layers);
    log::info("wrote {} ({}x{}) at {:.2f} s", a.request.output, run.image.width, run.image.height,
              seconds_since(start));
  }
  if (!a.request.bake.empty()) {
    if (!run.state) {
      log::warn("--bake needs a patch solution: --method path has none, so {} is not written", a.request.bake);
    } else {
      t0 = std::chrono::steady_clock::now();
      write_solution_bake(*run.state, a.request.bake, a.request.exposure, a.scale);
      record.timings.bake = seconds_since(t0);
    }
  }
  record.interrupted = record.interrupted || cancel;  // also a signal after the solver finished
  record.timings.total = seconds_since(start);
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
  sub->add_option("scene", a.request.scene,
                  "Built-in scene name, mesh file (.obj .ply .gltf .glb) or JSON scene (.json)")
      ->capture_default_str();
  sub->add_option("-o,--output", a.request.output,
                  "Output image; format by extension: .exr, .pfm (linear) or .png (sRGB)")
      ->capture_default_str();
  add_vec3_option(*sub, "--eye", a.request.eye, "Camera position x,y,z (default: the scene's camera, or framed)");
  add_vec3_option(*sub, "--target", a.request.target, "Camera look-at point x,y,z");
  add_vec3_option(*sub, "--up", a.request.up, "Camera up vector x,y,z");
  a.request.binding = bind_settings(*sub, a.request.settings, kRenderKeys);
  a.request.binding.option("rays")->excludes(a.request.binding.option("time_seconds"));
  sub->add_option("--stats", a.stats, "Write run statistics to this JSON file")->check(NonEmpty);
  sub->add_option("--bake", a.request.bake, "Write the patch solution as a vertex-coloured mesh (.ply, .gltf, .glb)")
      ->check(NonEmpty);
  sub->add_flag("-q,--quiet", a.quiet, "No log output and no progress bar (warnings and errors only)");
  sub->add_flag("-v,--verbose", a.verbose, "More log output");
  sub->add_flag("--progress", a.force_progress, "Show the progress bar even if stderr is not a terminal");
  sub->add_option("--exposure", a.request.exposure, "Exposure in stops for the PNG output and the bake colours")
      ->check(bound_validator(kExposureRange))
      ->capture_default_str();
  sub->add_flag("--tonemap", a.request.tonemap, "Reinhard tone mapping for the PNG output");
  sub->add_option("--scale", a.scale,
                  "Metres per scene unit: the bake's positions are multiplied by this (glTF is in metres)")
      ->check(bound_validator(kScaleRange))
      ->capture_default_str();
  sub->add_option("--sky", a.sky,
                  "Uniform sky (environment) radiance R,G,B (or one grey value) lighting the scene from all around")
      ->check(NonEmpty);
  sub->add_option("--light", a.lights,
                  "Quad emitter CX,CY,CZ,E1X,E1Y,E1Z,E2X,E2Y,E2Z,R,G,B: corner, two edges, radiance; emits toward "
                  "E1 x E2 (repeatable)")
      ->allow_extra_args(false);
  sub->add_option("--aov", a.request.aovs,
                  "Extra outputs, comma-separated: albedo, normal, depth (first hit), direct, indirect (image "
                  "pass split), noisy (the image before --denoise), variance (per pixel, of the film's mean); EXR: "
                  "layers <name>.R/G/B; PFM/PNG: files OUT.<name>.<ext>")
      ->delimiter(',')
      ->check(CLI::IsMember(kAovNames));
  sub->add_flag("--no-image", a.request.no_image,
                "Solve and write only the --bake (and --stats): no image pass, no image");
  sub->add_option("--write-every", a.request.write_every,
                  "Rewrite the output image every this many seconds while solving")
      ->check(bound_validator(Bound<double>{0, SolverOptions::kMaxSeconds}))
      ->capture_default_str();
  sub->add_flag("--preview", a.request.preview,
                "Show the patch solution (Le + Ld, interpolated) instead of running the image pass");
  sub->add_flag("--dry-run", a.request.dry_run,
                "Check the options, the outputs (really creating a file there) and the scene, then stop "
                "without rendering");
  sub->footer(
      "Exit codes: 0 done, 1 bad input or failure, 2 bad command line, 130 interrupted by Ctrl-C, 143 by "
      "SIGTERM (the outputs still hold the work done so far; a second signal ends at once, outputs "
      "untouched).\nNegative coordinates: write --eye=-1,2,3.");
  return {sub, [args] { return run_render(*args); }};
}

}  // namespace metrolux::cli
