// `metrolux bench scale [SCENE] --patches N,N,...`: how the world and the solver scale with the
// patch count (the memory budget at scale): tessellation and world-build time, the memory figure
// (world/memory_footprint.h) next to the process's peak resident memory, and the solver's time
// per transfer ray next to the raw caster's on the same mesh. scripts/plot_scale.sh plots it.
#include "metrolux/benchcli/bench_scale.h"

#include "metrolux/bench/throughput.h"
#include "metrolux/cli/settings.h"
#include "metrolux/geometry/tessellate.h"
#include "metrolux/io/stats.h"
#include "metrolux/scene/load.h"
#include "metrolux/solver/solver.h"
#include "metrolux/solver/solver_memory.h"
#include "metrolux/util/log.h"
#include "metrolux/world/memory_footprint.h"
#include "metrolux/util/timer.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

namespace metrolux::cli {
namespace {

// bench scale's settings: the table's (cli/settings.h: rays, threads, seed) and the command's own.
struct ScaleArgs {
  std::string scene = "cornell";
  std::vector<long long> patches = {100'000, 300'000, 1'000'000, 3'000'000};
  RunSettings settings;
  SettingsBinding binding;
  bool json = false;
  bool quiet = false;
};

// --patches: each count a tessellation target of at least one patch.
constexpr Bound<long long> kScalePatchesRange{1, TessellationOptions::kMaxPatches};

// Process CPU time (user + system, all threads) in seconds.
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

int run_bench_scale(ScaleArgs a) {
  if (a.quiet) log::set_level(log::Level::quiet);
  // Increasing sizes: the process's peak resident memory after a size is that size's peak (the
  // smaller ones before it held less and were freed).
  std::sort(a.patches.begin(), a.patches.end());
  FILE* out = a.json ? stderr : stdout;
  std::fprintf(out,
               "| patches | tessellation CPU s | world s | world B/patch | accounted B/patch | build peak B/patch | "
               "peak RSS B/patch | "
               "solver µs/ray (CPU) | raw µs/ray (CPU) | ratio raw/solver |\n");
  std::fprintf(out, "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  nlohmann::json rows = nlohmann::json::array();
  for (long long n : a.patches) {
    Scene scene = load_scene(a.scene);
    RunSettings e = a.settings;  // the scene's settings below the command line, as render does
    apply_scene_settings(e, scene.settings, a.binding);
    e.auto_patches = false;
    e.tessellation.target_patches = n;
    const WorldOptions wo = e.world_options();
    // Tessellation alone, timed in CPU seconds (it is serial: CPU time is what it costs on an
    // idle machine), on a copy, before the world is built.
    double tessellation_cpu = 0;
    {
      TriangleMesh copy = scene.mesh;
      const double c0 = cpu_seconds();
      tessellate(copy, wo.tessellation);
      tessellation_cpu = cpu_seconds() - c0;
    }
    const auto t0 = std::chrono::steady_clock::now();
    auto world = std::make_unique<World>(std::move(scene), wo);
    const double world_seconds = seconds_since(t0);
    const double patches = static_cast<double>(world->patch_count());
    const double world_per_patch = static_cast<double>(memory_footprint(*world, 0).total_bytes()) / patches;
    const uint64_t peak_world = peak_rss_bytes();

    const SolverOptions so = e.solver_options();
    const size_t raw_rays = static_cast<size_t>(std::min<long long>(so.rays, 1'000'000));
    const RaycastBenchResult raw =
        measure_raw_throughput(world->mesh(), world->caster(), so.threads, raw_rays, so.seed);
    SolverStats st;
    const double cpu0 = cpu_seconds();
    solve(*world, so, &st);
    const double solver_cpu = cpu_seconds() - cpu0;
    const uint64_t peak = peak_rss_bytes();
    // The solver's part as the solve allocated it (the sides it reached).
    const MemoryFootprint memory = memory_footprint(*world, static_cast<double>(st.bytes_per_patch));
    const double solver_us = 1e6 * solver_cpu / static_cast<double>(std::max(1LL, st.rays));
    const double raw_us = 1e6 * raw.cpu_seconds / static_cast<double>(std::max<size_t>(1, raw.rays));
    std::fprintf(out, "| %zu | %.2f | %.2f | %.1f | %.1f | %.1f | %.1f | %.2f | %.2f | %.2f |\n", world->patch_count(),
                 tessellation_cpu, world_seconds, world_per_patch, memory.bytes_per_patch(),
                 static_cast<double>(peak_world) / patches, static_cast<double>(peak) / patches, solver_us, raw_us,
                 solver_us > 0 ? raw_us / solver_us : 0.0);
    std::fflush(out);
    rows.push_back({{"patches", world->patch_count()},
                    {"tessellation_seconds", world->tessellation().seconds},
                    {"tessellation_cpu_seconds", tessellation_cpu},
                    {"world_seconds", world_seconds},
                    {"world_bytes_per_patch", world_per_patch},
                    {"peak_rss_bytes_after_world", peak_world},
                    {"memory", memory_to_json(memory, peak)},
                    {"bytes_per_patch", memory.bytes_per_patch()},
                    {"peak_rss_bytes_per_patch", static_cast<double>(peak) / patches},
                    {"rays", st.rays},
                    {"solver_seconds", st.seconds},
                    {"solver_cpu_seconds", solver_cpu},
                    {"solver_cpu_us_per_ray", solver_us},
                    {"raw_cpu_us_per_ray", raw_us},
                    {"raw_mrays_per_s", raw.mrays_per_s},
                    {"threads", st.threads}});
  }
  if (a.json)
    std::printf("%s\n", nlohmann::json({{"bench", "scale"}, {"scene", a.scene}, {"rows", rows}}).dump(2).c_str());
  return 0;
}

}  // namespace

Command add_bench_scale_command(CLI::App& bench) {
  auto args = std::make_shared<ScaleArgs>();
  CLI::App* sub = bench.add_subcommand(
      "scale",
      "Scaling with the patch count: tessellation time, bytes per patch (accounted and peak RSS), time per "
      "ray next to the raw caster's");
  sub->add_option("scene", args->scene, "Scene (built-in name or file)")->capture_default_str();
  sub->add_option("--patches", args->patches, "Patch counts to tessellate to, e.g. 1000000,5000000")
      ->delimiter(',')
      ->check(bound_validator(kScalePatchesRange))
      ->capture_default_str();
  args->binding = bind_settings(*sub, args->settings,
                                {{"rays", "", "Transfer rays of each solve (metropolis)"}, {"threads"}, {"seed"}});
  add_bench_output_flags(*sub, args->json, args->quiet);
  return {sub, [args] { return run_bench_scale(*args); }};
}

}  // namespace metrolux::cli
