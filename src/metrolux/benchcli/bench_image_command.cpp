// `metrolux bench image [SCENE...]`: the image pass's ray throughput beside the raw ray-casting
// limit of the same world (issue: an image pass that costs its rays). Per scene: the world as
// `render` builds it (--patches auto), a solve of --rays (feeding the smooth mode's pass its
// iterations, as `render --no-gather` does), then the image pass at --spp in each
// mode (final gather with 1 and 4 gather paths, the smooth mode) and the path tracer; for each,
// every ray the caster cast during it (raycast/ray_counter.h: primary, shadow, gather and
// continued-path rays) per process CPU-second, and the ratio to `bench raycast`'s incoherent
// closest-hit rays per CPU-second on the same mesh and thread count. CPU-seconds, not wall
// seconds: the machine may be shared.
#include "metrolux/bench/throughput.h"
#include "metrolux/benchcli/bench_image.h"
#include "metrolux/cli/render_run.h"
#include "metrolux/cli/settings.h"
#include "metrolux/raycast/ray_counter.h"
#include "metrolux/render/framing.h"
#include "metrolux/render/image_pass.h"
#include "metrolux/render/path_tracer.h"
#include "metrolux/scene/load.h"
#include "metrolux/util/log.h"
#include "metrolux/util/timer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>

namespace metrolux::cli {
namespace {

// bench image's settings: the table's (cli/settings.h: rays, spp, width, height, threads, seed,
// with this command's defaults) and the command's own.
struct BenchImageArgs {
  std::vector<std::string> scenes;
  RunSettings settings = [] {
    RunSettings s;
    s.solver.rays = 200'000;  // solver rays before the image pass
    s.spp = 4;
    s.width = s.height = 256;  // a framed scene's size; a scene's camera keeps its own unless set
    return s;
  }();
  SettingsBinding binding;
  float guide = 0.3f;  // the guided modes' gather-guide fraction (docs/RESULTS.md "Gather guided by the solution")
  std::vector<std::string> modes;  // empty: all of kModes
  bool json = false;
  bool quiet = false;
};

// The modes measured, in order: the final gather with 1 and 4 gather paths (with the guide as
// set, render/gather_guide.h), with 4 and no guide, the smooth mode (--no-gather), the path tracer.
const std::vector<std::string> kModes = {"gather1", "gather4", "gather4-unguided", "smooth", "path"};

struct Measured {
  uint64_t rays = 0;
  double cpu_seconds = 0, wall_seconds = 0;
};

template <typename F>
Measured measure(F&& work) {
  Measured m;
  const uint64_t r0 = total_rays_cast();
  const double c0 = process_cpu_seconds();
  const auto t0 = SteadyClock::now();
  work();
  m.wall_seconds = seconds_since(t0);
  m.cpu_seconds = process_cpu_seconds() - c0;
  m.rays = total_rays_cast() - r0;
  return m;
}

int run_bench_image(BenchImageArgs a) {
  if (a.quiet) log::set_level(log::Level::quiet);
  if (a.scenes.empty()) a.scenes = {"cornell"};
  if (a.modes.empty()) a.modes = kModes;
  auto wanted = [&](const std::string& m) { return std::find(a.modes.begin(), a.modes.end(), m) != a.modes.end(); };
  nlohmann::json rows = nlohmann::json::array();
  FILE* out = a.json ? stderr : stdout;
  std::fprintf(out,
               "| scene | patches | pixels | mode | spp | rays | rays/sample | CPU s | Mrays/CPU-s | raw Mrays/CPU-s | "
               "ratio |\n");
  std::fprintf(out, "|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& name : a.scenes) {
    Scene scene = load_scene(name);
    RunSettings e = a.settings;  // the scene's settings below the command line, as render does
    apply_scene_settings(e, scene.settings, a.binding);
    RenderRequest camera_request;
    camera_request.binding = a.binding;
    const Camera camera = make_render_camera(scene, camera_request, e);
    const int spp = e.spp;
    SolverOptions so = e.solver_options();
    const std::unique_ptr<World> world =
        build_patch_world(std::move(scene), e, e.auto_patches, so, nullptr, false).world;
    // The smooth mode's pass exists during the solve, as in `render --no-gather`: its glossy
    // term then reads representative snapshots (no ray is cast for them; its compose is measured).
    ImagePassOptions smooth_options = e.image_pass_options();
    smooth_options.spp = spp;
    smooth_options.passes = 1;
    smooth_options.gather = false;
    ImagePass smooth_pass(*world, camera, smooth_options);
    SolverCallbacks callbacks;
    if (wanted("smooth")) callbacks.on_iteration = smooth_pass.iteration_callback();
    const RadianceState state = solve(*world, so, nullptr, callbacks);
    // The limit: incoherent closest-hit rays from surface points on this world's mesh.
    const RaycastBenchResult raw = measure_raw_throughput(world->mesh(), world->caster(), e.threads, 1'000'000, e.seed);
    const double raw_rate = raw.cpu_seconds > 0 ? double(raw.rays) / raw.cpu_seconds * 1e-6 : 0;
    const long long samples = static_cast<long long>(spp) * camera.width * camera.height;

    auto row = [&](const std::string& mode, const Measured& m) {
      const double rate = m.cpu_seconds > 0 ? double(m.rays) / m.cpu_seconds * 1e-6 : 0;
      const double ratio = raw_rate > 0 ? rate / raw_rate : 0;
      std::fprintf(out, "| %s | %zu | %d | %s | %d | %llu | %.2f | %.2f | %.2f | %.2f | %.2f |\n", name.c_str(),
                   world->patch_count(), camera.width * camera.height, mode.c_str(), spp,
                   static_cast<unsigned long long>(m.rays), double(m.rays) / double(samples), m.cpu_seconds, rate,
                   raw_rate, ratio);
      std::fflush(out);
      rows.push_back({{"scene", name},
                      {"patches", world->patch_count()},
                      {"width", camera.width},
                      {"height", camera.height},
                      {"mode", mode},
                      {"spp", spp},
                      {"rays", m.rays},
                      {"camera_samples", samples},
                      {"cpu_seconds", m.cpu_seconds},
                      {"wall_seconds", m.wall_seconds},
                      {"mrays_per_cpu_s", rate},
                      {"raw_mrays_per_cpu_s", raw_rate},
                      {"ratio_to_raw", ratio}});
    };

    struct Mode {
      std::string key, name;
      bool gather;
      int gather_rays;
      bool guided = true;
    };
    for (const Mode& mode :
         {Mode{"gather1", "gather 1", true, 1}, Mode{"gather4", "gather 4", true, 4},
          Mode{"gather4-unguided", "gather 4 unguided", true, 4, false}, Mode{"smooth", "smooth", false, 1}}) {
      if (!wanted(mode.key)) continue;
      ImagePassOptions po = e.image_pass_options();
      po.spp = spp;
      po.passes = 1;
      po.gather = mode.gather;
      po.gather_rays = mode.gather_rays;
      po.guide.fraction = mode.guided ? a.guide : 0.0f;
      // The whole image pass: its construction and compose (the smooth mode's compose only).
      row(mode.name, measure([&] {
            if (!mode.gather) {
              (void)smooth_pass.compose(state);
              return;
            }
            ImagePass pass(*world, camera, po);
            (void)pass.compose(state);
          }));
    }
    PathTracerOptions pt;
    pt.film.spp = spp;
    pt.film.seed = e.seed;
    pt.film.threads = e.threads;
    if (wanted("path")) row("path", measure([&] { (void)PathTracer(*world, pt).render(camera); }));
  }
  if (a.json) std::printf("%s\n", nlohmann::json{{"bench", "image"}, {"rows", rows}}.dump(2).c_str());
  return 0;
}

}  // namespace

Command add_bench_image_command(CLI::App& bench) {
  auto args = std::make_shared<BenchImageArgs>();
  BenchImageArgs& a = *args;
  CLI::App* sub = bench.add_subcommand(
      "image",
      "Image-pass rays per CPU-second (final gather, smooth mode, path tracer) beside the raw ray-casting limit of "
      "the same world (default scene: cornell)");
  sub->add_option("scenes", a.scenes, "Scenes (built-in names or files)");
  a.binding = bind_settings(*sub, a.settings,
                            {{"rays", "", "Solver transfer rays before the image pass"},
                             {"spp", "", "Camera samples per pixel of each image pass"},
                             {"width", "", "Image width (default: the scene camera's; a framed scene's this)"},
                             {"height", "", "Image height (default: the scene camera's; a framed scene's this)"},
                             {"threads"},
                             {"seed"},
                             {"patches"}});
  sub->add_option("--gather-guide", a.guide, "Gather-guide fraction of the guided gather modes (0: off)")
      ->check(CLI::Range(0.0f, 0.999f))
      ->capture_default_str();
  sub->add_option("--modes", a.modes, "Modes to measure (default: all)")->check(CLI::IsMember(kModes))->delimiter(',');
  add_bench_output_flags(*sub, a.json, a.quiet);
  return {sub, [args] { return run_bench_image(*args); }};
}

}  // namespace metrolux::cli
