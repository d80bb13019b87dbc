// `metrolux bench raycast|solver [SCENE...]`: ray throughput of the caster alone, and of the
// solver next to it (our Mrays/s beside the raw ray-casting limit).
// `metrolux bench compare` (error against a reference at equal time) is in
// bench_compare_command.cpp.
#include "metrolux/benchcli/bench_command.h"

#include "metrolux/benchcli/bench_compare.h"
#include "metrolux/benchcli/bench_statue.h"
#include "metrolux/benchcli/bench_image.h"
#include "metrolux/benchcli/bench_noise.h"
#include "metrolux/benchcli/bench_scale.h"
#include "metrolux/cli/common.h"
#include "metrolux/cli/settings.h"
#include "metrolux/io/stats.h"
#include "metrolux/bench/throughput.h"
#include "metrolux/scene/load.h"
#include "metrolux/solver/solver.h"
#include "metrolux/util/atomic_file.h"
#include "metrolux/util/log.h"

#include <tbb/task_arena.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>

namespace metrolux::cli {
namespace {

// bench raycast's settings: the table's (cli/settings.h: rays, threads, seed) and its own.
struct BenchArgs {
  std::vector<std::string> scenes;
  RunSettings settings;
  bool json = false;  // --json: JSON on stdout, the table on stderr
  bool quiet = false;
};

int all_threads(int threads) { return threads > 0 ? threads : tbb::this_task_arena::max_concurrency(); }

// --json, the same in every command: the result as JSON on stdout; the human-readable table
// (written as it is measured) then goes to stderr.
FILE* table_stream(bool json) { return json ? stderr : stdout; }
void print_json(const nlohmann::json& j) { std::printf("%s\n", j.dump(2).c_str()); }

// The default solver-bench scenes: the built-in room and McGuire's original Cornell box, looked
// in data/scenes (find_scene_file).
std::vector<std::string> default_solver_scenes() {
  std::vector<std::string> scenes = {"room"};
  if (auto p = find_scene_file("cornell_box_mcguire/CornellBox-Original.obj")) scenes.push_back(*p);
  return scenes;
}

int run_bench_raycast(BenchArgs a) {
  if (a.quiet) log::set_level(log::Level::quiet);
  if (a.scenes.empty()) a.scenes = {"cornell"};
  const size_t rays = static_cast<size_t>(a.settings.solver.rays);
  const int threads = all_threads(a.settings.threads);
  const uint64_t seed = a.settings.seed;
  nlohmann::json rows = nlohmann::json::array();
  FILE* out = table_stream(a.json);
  std::fprintf(out, "| scene | triangles | Mrays/s (1 thread) | Mrays/s (%d threads) | hit fraction |\n", threads);
  std::fprintf(out, "|---|---:|---:|---:|---:|\n");
  for (const auto& name : a.scenes) {
    Scene scene = load_scene(name);
    auto caster = make_embree_caster(scene.mesh);
    RaycastBenchResult one = measure_raw_throughput(scene.mesh, *caster, 1, rays, seed);
    RaycastBenchResult all = measure_raw_throughput(scene.mesh, *caster, threads, rays, seed);
    std::fprintf(out, "| %s | %zu | %.2f | %.2f | %.3f |\n", name.c_str(), scene.mesh.triangle_count(), one.mrays_per_s,
                 all.mrays_per_s, all.hit_fraction);
    std::fflush(out);
    rows.push_back({{"scene", name},
                    {"triangles", scene.mesh.triangle_count()},
                    {"rays", rays},
                    {"mrays_per_s_1_thread", one.mrays_per_s},
                    {"threads", all.threads},
                    {"mrays_per_s_all_threads", all.mrays_per_s},
                    {"hit_fraction", all.hit_fraction}});
  }
  if (a.json) print_json({{"bench", "raycast"}, {"rows", rows}});
  return 0;
}

// bench solver's settings: the table's (cli/settings.h) and the command's own.
struct BenchSolverArgs {
  std::vector<std::string> scenes;
  RunSettings settings = [] {
    RunSettings s;
    s.auto_patches = false;  // solver micro-benchmarks on fixed patches (--patches N or as loaded)
    return s;
  }();
  SettingsBinding binding;
  std::vector<long long> patch_counts;  // --patch-counts: each scene tessellated to each count
  bool json = false;                    // --json: JSON on stdout, the table on stderr
  bool quiet = false;
};

// One scene at one patch count: the raw caster and both solver methods on the same mesh, thread
// count and rays, as rates per CPU-second (all threads' CPU time: comparable when the machine is
// shared, where wall time is not) with the wall rate beside them. Two raw limits: bench
// raycast's rays (area-uniform points on either side, cosine directions) and the solver's own
// (make_solver_rays on the mapping of the solved state: from the sides by power, as the solver
// shoots them), and the mapping's own rate without deposits, fold or update
// (measure_map_throughput), so that the gap splits into ray distribution, mapping and the rest.
// `first` holds the rate of each method at the scene's first patch count, for the scaling column.
void bench_solver_row(const std::string& name, const BenchSolverArgs& a, long long patches, FILE* out,
                      nlohmann::json& rows, std::map<std::string, double>& first) {
  Scene scene = load_scene(name);
  RunSettings e = a.settings;  // the scene's settings below the command line, as render does
  apply_scene_settings(e, scene.settings, a.binding);
  if (patches >= 0) {
    e.auto_patches = false;
    e.tessellation.target_patches = patches;
  }
  World world(std::move(scene), e.world_options());
  // Raw caster throughput on the same mesh and thread count (capped ray count: it is a rate).
  const size_t raw_rays = static_cast<size_t>(std::min<long long>(e.solver.rays, 2'000'000));
  RaycastBenchResult raw = measure_raw_throughput(world.mesh(), world.caster(), e.threads, raw_rays, e.seed);
  struct Run {
    SolverMethod method;
    SolverStats stats;
    double cpu = 0;
  };
  std::vector<Run> runs;
  std::optional<RadianceState> solved;
  for (SolverMethod method : {SolverMethod::metropolis, SolverMethod::shooting}) {
    SolverOptions so = e.solver_options();
    so.method = method;
    so.time_seconds = 0;  // bench solver measures at equal rays
    Run run{method, {}, 0};
    const double cpu0 = process_cpu_seconds();
    solved.emplace(solve(world, so, &run.stats));
    run.cpu = process_cpu_seconds() - cpu0;
    runs.push_back(std::move(run));
  }
  const BasicMethod basic(world, *solved);
  const RaycastBenchResult raw_solver =
      measure_cast_throughput(world.caster(), make_solver_rays(basic, raw_rays, e.seed), e.threads);
  const RaycastBenchResult map = measure_map_throughput(basic, e.threads, raw_rays, e.seed);
  for (const Run& run : runs) {
    const SolverStats& st = run.stats;
    const double mrays = st.rays_per_second * 1e-6;
    const double mrays_cpu = run.cpu > 0 ? static_cast<double>(st.rays) / run.cpu * 1e-6 : 0;
    const double ratio = raw.mrays_per_cpu_s > 0 ? mrays_cpu / raw.mrays_per_cpu_s : 0;
    const double ratio_solver = raw_solver.mrays_per_cpu_s > 0 ? mrays_cpu / raw_solver.mrays_per_cpu_s : 0;
    const std::string key = name + "/" + to_string(run.method);
    if (!first.contains(key)) first[key] = mrays_cpu;
    const double scaling = first[key] > 0 ? mrays_cpu / first[key] : 0;
    std::fprintf(out,
                 "| %s | %zu | %d | %s | %lld | %.2f | %.3f | %.3f | **%.2f** | %.3f | **%.2f** | %.3f | %.2f | %.2f | "
                 "%.3f | %zu |\n",
                 name.c_str(), world.patch_count(), st.threads, to_string(run.method), st.rays, run.cpu, mrays_cpu,
                 raw.mrays_per_cpu_s, ratio, raw_solver.mrays_per_cpu_s, ratio_solver, map.mrays_per_cpu_s, scaling,
                 mrays, st.acceptance_rate, st.bytes_per_patch);
    std::fflush(out);
    nlohmann::json row = {{"scene", name},
                          {"patches", world.patch_count()},
                          {"method", to_string(run.method)},
                          {"rays", st.rays},
                          {"steps", st.steps},
                          {"seconds", st.seconds},
                          {"cpu_seconds", run.cpu},
                          {"mrays_per_s", mrays},
                          {"mrays_per_cpu_s", mrays_cpu},
                          {"raw_mrays_per_s", raw.mrays_per_s},
                          {"raw_mrays_per_cpu_s", raw.mrays_per_cpu_s},
                          {"raw_hit_fraction", raw.hit_fraction},
                          {"raw_threads", raw.threads},
                          {"ratio_to_raw", ratio},
                          {"raw_solver_rays_mrays_per_cpu_s", raw_solver.mrays_per_cpu_s},
                          {"raw_solver_rays_hit_fraction", raw_solver.hit_fraction},
                          {"ratio_to_raw_solver_rays", ratio_solver},
                          {"map_only_mrays_per_cpu_s", map.mrays_per_cpu_s},
                          {"rate_relative_to_first_patch_count", scaling},
                          {"acceptance_rate", st.acceptance_rate},
                          {"bytes_per_patch", st.bytes_per_patch},
                          {"threads", st.threads}};
    row["solver"] = solver_stats_to_json(st);
    rows.push_back(row);
  }
}

int run_bench_solver(BenchSolverArgs a) {
  if (a.quiet) log::set_level(log::Level::quiet);
  if (a.scenes.empty()) a.scenes = default_solver_scenes();
  for (long long n : a.patch_counts)
    if (n < 0 || n > TessellationOptions::kMaxPatches) usage_fail("--patch-counts: {} is out of range", n);
  nlohmann::json rows = nlohmann::json::array();
  FILE* out = table_stream(a.json);
  std::fprintf(out,
               "| scene | patches | threads | method | rays | CPU s | Mrays/CPU-s | raw Mrays/CPU-s | ratio to raw | "
               "raw on solver rays | ratio to that | map only | rate vs first patch count | Mrays/s (wall) | "
               "acceptance | bytes/patch |\n");
  std::fprintf(out, "|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::map<std::string, double> first;
  for (const auto& name : a.scenes) {
    if (a.patch_counts.empty())
      bench_solver_row(name, a, -1, out, rows, first);
    else
      for (long long n : a.patch_counts) bench_solver_row(name, a, n, out, rows, first);
  }
  if (a.json) print_json({{"bench", "solver"}, {"rows", rows}});
  return 0;
}

void add_raycast_options(CLI::App* sub, BenchArgs& a) {
  sub->add_option("scenes", a.scenes, "Scenes (built-in names or files)");
  bind_settings(*sub, a.settings,
                {{"rays", "", "Rays per measurement"},
                 {"threads", "", "Threads for the multi-threaded runs (0: all cores)"},
                 {"seed"}});
  add_bench_output_flags(*sub, a.json, a.quiet);
}

}  // namespace

Command add_bench_command(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks: raw ray casting, solver throughput, error at equal time");
  bench->require_subcommand(1);
  auto raycast_args = std::make_shared<BenchArgs>();
  CLI::App* raycast = bench->add_subcommand(
      "raycast", "Raw incoherent closest-hit throughput of the Embree caster (default scene: cornell)");
  add_raycast_options(raycast, *raycast_args);
  auto solver_args = std::make_shared<BenchSolverArgs>();
  CLI::App* solver =
      bench->add_subcommand("solver",
                            "Solver throughput of metropolis and shooting next to the raw caster (default: room and "
                            "data/scenes/cornell_box_mcguire/CornellBox-Original.obj)");
  solver->add_option("scenes", solver_args->scenes, "Scenes (built-in names or files)");
  solver_args->binding = bind_settings(*solver, solver_args->settings, kBenchSolverKeys);
  solver
      ->add_option("--patch-counts", solver_args->patch_counts,
                   "Run each scene tessellated to each of these patch counts (overrides --patches; the scaling "
                   "column is the rate relative to the first count)")
      ->delimiter(',');
  add_bench_output_flags(*solver, solver_args->json, solver_args->quiet);
  Command compare = add_bench_compare_command(*bench);
  Command statue = add_bench_statue_command(*bench);
  Command image = add_bench_image_command(*bench);
  Command scale = add_bench_scale_command(*bench);
  Command noise = add_bench_noise_command(*bench);
  return {bench, [=] {
            if (raycast->parsed()) return run_bench_raycast(*raycast_args);
            if (compare.app->parsed()) return compare.run();
            if (statue.app->parsed()) return statue.run();
            if (image.app->parsed()) return image.run();
            if (scale.app->parsed()) return scale.run();
            if (noise.app->parsed()) return noise.run();
            return run_bench_solver(*solver_args);
          }};
}

}  // namespace metrolux::cli
