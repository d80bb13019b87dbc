// `metrolux bench compare [SCENE...]`: for every scene a cached long path-traced
// reference, then metropolis, shooting and the path tracer at equal wall time (each --times
// budget) and the two solver methods at equal rays (--rays), each scored against the reference
// (RMSE, relMSE); the headline is relMSE(metropolis) / relMSE(other) at equal time.
// The logic lives in bench/benchmark.h, the tables in bench/bench_report.h.
#include "metrolux/benchcli/bench_compare.h"
#include "metrolux/cli/settings.h"
#include "metrolux/image/compare.h"
#include "metrolux/bench/bench_report.h"
#include "metrolux/bench/throughput.h"
#include "metrolux/bench/benchmark.h"
#include "metrolux/scene/load.h"
#include "metrolux/util/atomic_file.h"
#include "metrolux/solver/auto_patches.h"
#include "metrolux/util/log.h"

#include <tbb/task_arena.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

namespace metrolux::cli {
namespace {

// bench compare's own defaults: small images, the image pass's spp.
RunSettings compare_defaults() {
  RunSettings s;
  s.width = s.height = 128;
  s.spp = kDefaultImageSpp;
  return s;
}

constexpr double kMaxSeconds = 3600;

struct CompareArgs {
  std::vector<std::string> scenes;
  RunSettings settings = compare_defaults();  // the table's settings (cli/settings.h)
  SettingsBinding binding;
  int reference_spp = 2048;
  std::vector<double> times = {1, 4};  // equal-time budgets, seconds
  // Share of an equal-time budget for the image pass: its camera-sample noise is most of the
  // error of a solver run at every budget (the solution's own error, seen through the final
  // gather, is far smaller once the solver has a few hundred thousand rays; README, error
  // against time), so most of the time goes to it.
  double image_fraction = 0.8;
  std::string cache, markdown;
  bool json = false;  // --json: JSON on stdout, the tables on stderr
  bool quiet = false;
};

// $XDG_CACHE_HOME/metrolux/bench, else $HOME/.cache/metrolux/bench, else build/bench-cache.
std::string default_cache_dir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::string(xdg) + "/metrolux/bench";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/metrolux/bench";
  return "build/bench-cache";
}

void write_text(const std::string& text, const std::string& path) { write_file_atomically(path, text); }

std::vector<double> validate(CompareArgs& a) {
  const std::vector<double> times = a.times;
  if (a.cache.empty()) a.cache = default_cache_dir();
  std::error_code ec;
  std::filesystem::create_directories(a.cache, ec);
  if (!std::filesystem::is_directory(a.cache, ec))
    usage_fail("--cache {}: not a directory and cannot be created", a.cache);
  if (access(a.cache.c_str(), W_OK) != 0) usage_fail("--cache {}: the directory is not writable", a.cache);
  if (!a.markdown.empty()) require_writable_path(a.markdown, "--markdown");
  return times;
}

std::vector<std::string> default_scenes() {
  std::vector<std::string> scenes = {"cornell", "room"};
  if (std::filesystem::exists("tests/data/quad_room/room.json")) scenes.push_back("tests/data/quad_room/room.json");
  if (auto p = find_scene_file("cornell_box_mcguire/CornellBox-Original.obj")) scenes.push_back(*p);
  return scenes;
}

Camera bench_camera(const Scene& scene, int width, int height) {
  Camera cam = scene.has_camera ? scene.camera : frame_camera(bounds_of(scene.mesh), width, height);
  cam.width = width;
  cam.height = height;
  return cam;
}

int run_bench_compare(CompareArgs a) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<double> times = validate(a);
  if (a.quiet) log::set_level(log::Level::quiet);
  if (a.scenes.empty()) a.scenes = default_scenes();
  const RunSettings& cli = a.settings;
  const int threads = cli.threads > 0 ? cli.threads : tbb::this_task_arena::max_concurrency();

  // Load every scene first, so that a bad file fails before any long work.
  std::vector<Scene> scenes;
  for (const std::string& name : a.scenes) scenes.push_back(load_scene(name));

  ReferenceSpec spec;
  spec.spp = a.reference_spp;
  BenchReport report;
  report.reference_spp = spec.spp;
  report.settings = settings_to_json(cli);
  report.settings.update({{"scenes", a.scenes},
                          {"reference_spp", a.reference_spp},
                          {"reference_seed", spec.seed},
                          {"times", times},
                          {"threads", threads},
                          {"image_spp", cli.spp},
                          {"image_fraction", a.image_fraction},
                          {"path_spp_per_pass", MethodSettings{}.path_spp_per_pass},
                          {"cache", a.cache}});

  for (size_t i = 0; i < scenes.size(); ++i) {
    const std::string& name = a.scenes[i];
    Scene& scene = scenes[i];
    RunSettings e = cli;  // the scene's settings below the command line, as render does
    apply_scene_settings(e, scene.settings, a.binding);
    MethodSettings ms;
    ms.solver = e.solver_options();
    ms.image = e.image_pass_options();
    const long long rays = e.solver.rays;
    const Camera camera = bench_camera(scene, e.width, e.height);
    const std::string key = reference_cache_key(scene, camera, spec);
    const std::string cache_path =
        (std::filesystem::path(a.cache) / reference_file_name(name, camera, spec, key)).string();
    // --patches auto: the solver methods get the world `render` would build for each budget
    // (its pilot solve and tessellation counted in the run's time); the reference and the path
    // tracer use the mesh as loaded.
    const bool auto_patches = e.auto_patches;
    const Scene loaded = auto_patches ? scene : Scene{};
    WorldOptions wo = e.world_options();
    if (auto_patches) wo.tessellation.target_patches = 0;
    World world(std::move(scene), wo);
    log::info("bench compare: {} ({} {}, {}x{})", name, world.patch_count(),
              auto_patches ? "triangles; solver patches: auto" : "patches", camera.width, camera.height);
    // The world of the solver runs for a budget (nullptr: `world`), the pilot's state carried
    // over to it (solver/auto_patches.h), and the seconds it took.
    std::optional<RadianceState> pilot_state;
    auto solver_world = [&](const MethodBudget& b, double& build_seconds) -> std::unique_ptr<World> {
      build_seconds = 0;
      pilot_state.reset();
      if (!auto_patches) return nullptr;
      const auto t0 = std::chrono::steady_clock::now();
      SolverOptions so = ms.solver;
      // A time budget: the patches are sized for the solver's share of it (the image pass has the rest).
      so.time_seconds = b.kind == MethodBudget::Kind::time ? solver_seconds_for(b.value, b.image_seconds_estimate) : 0;
      if (b.kind == MethodBudget::Kind::rays) so.rays = static_cast<long long>(b.value);
      auto w = build_auto_patch_world(loaded, so, {}, nullptr, nullptr, wo, &pilot_state);
      build_seconds = seconds_since(t0);
      return w;
    };

    ReferenceImage ref = load_or_render_reference(world, camera, spec, e.threads, cache_path);
    report.references.push_back({name, ref.path, spec.spp, camera.width, camera.height, ref.from_cache, ref.seconds});

    const size_t raw_rays = static_cast<size_t>(std::clamp<long long>(rays, 100'000, 1'000'000));
    const RaycastBenchResult raw = measure_raw_throughput(world.mesh(), world.caster(), threads, raw_rays, e.seed);

    auto score = [&](MethodRun run) {
      ScoredRun s;
      s.scene = name;
      s.error = compare_images(run.image, ref.image);
      s.raw_mrays_per_s = raw.mrays_per_s;
      run.image = Image();  // the table needs the numbers only
      s.run = std::move(run);
      log::info("  {} {} {:g}: {:.2f} s, relMSE {:.4g}, RMSE {:.4g}", s.run.method, to_string(s.run.budget.kind),
                s.run.budget.value, s.run.seconds, s.error.rel_mse, s.error.rmse);
      return s;
    };

    // Equal rays first (image pass at --image-spp): these runs also measure how long the image
    // pass takes on this scene, from which the equal-time runs size theirs (plan_image_pass).
    std::vector<ScoredRun> ray_runs;
    double fixed_seconds = 0, compose_seconds = 0;
    MethodBudget ray_budget;
    ray_budget.kind = MethodBudget::Kind::rays;
    ray_budget.value = static_cast<double>(rays);
    double build_seconds = 0;
    const std::unique_ptr<World> ray_world = solver_world(ray_budget, build_seconds);
    for (SolverMethod method : {SolverMethod::metropolis, SolverMethod::shooting}) {
      MethodRun run = run_solver_method(ray_world ? *ray_world : world, camera, method, ray_budget, ms,
                                        pilot_state ? &*pilot_state : nullptr);
      run.seconds += build_seconds;
      ray_runs.push_back(score(std::move(run)));
      const MethodRun& r = ray_runs.back().run;
      fixed_seconds = std::max(fixed_seconds, r.image_fixed_seconds);
      compose_seconds = std::max(compose_seconds, r.image_seconds - r.image_fixed_seconds);
    }
    for (double t : times) {
      // The final gather's pass runs by time after the solve (run_solver_method): the solver
      // gets (1 - image_fraction) of the budget. The smooth pass renders a planned spp.
      ImagePassPlan plan = plan_image_pass(t, a.image_fraction, ms.image.spp, fixed_seconds, compose_seconds);
      const bool image_by_time = ms.image.gather && a.image_fraction > 0;
      if (image_by_time) plan.seconds_estimate = a.image_fraction * t;
      MethodBudget b;
      b.kind = MethodBudget::Kind::time;
      b.value = t;
      b.image_by_time = image_by_time;
      b.image_seconds_estimate = plan.seconds_estimate;
      if (!image_by_time && t - plan.seconds_estimate < kMinSolverFraction * t)
        log::warn(
            "{}: the image pass ({} spp) alone takes about {:.2f} s, more than the {:g} s budget allows; the "
            "solver gets {:.2f} s and the run takes longer than {:g} s (see the wall-time column)",
            name, plan.spp, plan.seconds_estimate, t, solver_seconds_for(t, plan.seconds_estimate), t);
      MethodSettings ms_t = ms;
      ms_t.image.spp = plan.spp;
      // Auto patches: the patch budget follows the solver's share of the time (not the whole
      // budget, most of which goes to the image pass), and the pilot and the tessellation come
      // out of the run's time.
      MethodBudget b_patches = b;
      b_patches.value = solver_seconds_for(t, plan.seconds_estimate);
      const std::unique_ptr<World> time_world = solver_world(b_patches, build_seconds);
      MethodBudget b_solver = b;
      b_solver.value = std::max(t - build_seconds, kMinSolverFraction * t);
      b_solver.image_seconds_estimate = std::min(plan.seconds_estimate, (1 - kMinSolverFraction) * b_solver.value);
      for (SolverMethod method : {SolverMethod::metropolis, SolverMethod::shooting}) {
        MethodRun run = run_solver_method(time_world ? *time_world : world, camera, method, b_solver, ms_t,
                                          pilot_state ? &*pilot_state : nullptr);
        run.budget = b;
        run.seconds += build_seconds;
        report.runs.push_back(score(std::move(run)));
      }
      report.runs.push_back(score(run_path_method(world, camera, b, ms)));
    }
    for (ScoredRun& r : ray_runs) report.runs.push_back(std::move(r));
  }
  report.total_seconds = seconds_since(start);

  const std::string md = bench_report_markdown(report);
  std::fputs(md.c_str(), a.json ? stderr : stdout);
  std::fflush(a.json ? stderr : stdout);
  if (!a.markdown.empty()) write_text(md, a.markdown);
  if (a.json) std::printf("%s\n", bench_report_json(report).dump(2).c_str());
  log::info("bench compare: {:.1f} s in all", report.total_seconds);
  return 0;
}

}  // namespace

std::optional<std::string> find_scene_file(const std::string& relative) {
  std::vector<std::string> dirs = {"data/scenes", METROLUX_DATA_DIR "/scenes", "../shared/scenes"};
  if (const char* env = std::getenv("METROLUX_LARGE_SCENES"); env && *env) dirs.insert(dirs.begin(), env);
  for (const auto& d : dirs) {
    std::string p = d + "/" + relative;
    if (std::filesystem::exists(p)) return p;
  }
  return std::nullopt;
}

Command add_bench_compare_command(CLI::App& bench) {
  auto args = std::make_shared<CompareArgs>();
  CompareArgs& a = *args;
  CLI::App* sub = bench.add_subcommand(
      "compare",
      "Error against a cached path-traced reference of metropolis, shooting and the path tracer at equal "
      "time, and of the solver methods at equal rays (default scenes: cornell, room and "
      "data/scenes/cornell_box_mcguire/CornellBox-Original.obj)");
  sub->add_option("scenes", a.scenes, "Scenes (built-in names or files)");
  a.binding = bind_settings(*sub, a.settings, kBenchCompareKeys);
  sub->add_option("--reference-spp", a.reference_spp, "Path-traced samples per pixel of the reference")
      ->check(CLI::Range(1, ImagePassOptions::kMaxSpp))
      ->capture_default_str();
  sub->add_option("--times", a.times,
                  "Equal-time budgets in seconds, comma-separated (each run: solve + image "
                  "pass, or the path tracer's film)")
      ->delimiter(',')
      ->check(PositiveUpTo(kMaxSeconds))
      ->default_str("1,4");
  sub->add_option("--image-fraction", a.image_fraction,
                  "Share of an equal-time budget for the image pass, [0, 1): the solver gets the rest, then the "
                  "final gather renders passes until the budget is spent (0: always --image-spp)")
      ->check(bound_validator(Bound<double>{0, 1, false, true}))
      ->capture_default_str();
  sub->add_option("--cache", a.cache,
                  "Reference image cache directory (default: $XDG_CACHE_HOME/metrolux/bench or "
                  "~/.cache/metrolux/bench); files are keyed by scene content, camera and reference spp");
  sub->add_flag("--json", a.json, "Print the results as JSON on stdout (the tables go to stderr)");
  sub->add_option("--markdown", a.markdown, "Also write the markdown tables to this file")->check(NonEmpty);
  sub->add_flag("-q,--quiet", a.quiet, "No log output");
  return {sub, [args] { return run_bench_compare(*args); }};
}

}  // namespace metrolux::cli
