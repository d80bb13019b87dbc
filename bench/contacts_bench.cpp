// Cost of finding the buried regions at contacts (world/open_area.h): the OpenArea
// precomputation alone (components, orientation, probe rays) on McGuire's CornellBox-Original at
// 1500 patches and on the 262k-triangle Tungsten staircase, next to the rest of the World build
// (tessellation, BVH, tables). Scenes are found by find_scene_file (data/scenes; the staircase in
// $METROLUX_LARGE_SCENES). The before/after errors against the path tracer are printed by the contact tests
// (test_render --gtest_filter='*Contact*').
#include "metrolux/benchcli/bench_compare.h"
#include "metrolux/scene/load.h"
#include "metrolux/world/world.h"
#include "metrolux/util/log.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>

namespace {

void open_area_scene(benchmark::State& state, const char* relative, long long patches) {
  const auto path = metrolux::cli::find_scene_file(relative);
  if (!path) {
    state.SkipWithError(
        "scene not found: the staircase is looked for in $METROLUX_LARGE_SCENES (default ../shared/scenes)");
    return;
  }
  metrolux::log::set_level(metrolux::log::Level::quiet);
  metrolux::WorldOptions wo;
  wo.tessellation.target_patches = patches;
  wo.contacts.enabled = false;
  const auto t0 = std::chrono::steady_clock::now();
  const metrolux::World world(metrolux::load_scene(*path), wo);
  const double world_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<bool> emits(world.patch_count());
  for (size_t i = 0; i < emits.size(); ++i) emits[i] = world.material(i).is_emissive();
  metrolux::OpenAreaStats stats;
  for (auto _ : state) {
    const metrolux::OpenArea open(world.mesh(), world.caster(), emits, world.scene_scale(), {});
    stats = open.stats();
    benchmark::DoNotOptimize(open.fraction(0));
  }
  state.counters["patches"] = static_cast<double>(world.patch_count());
  state.counters["buried_sides"] = static_cast<double>(stats.buried_sides);
  state.counters["partial_sides"] = static_cast<double>(stats.partial_sides);
  state.counters["probe_rays"] = static_cast<double>(stats.probe_rays);
  state.counters["world_build_s"] = world_seconds;
}
BENCHMARK_CAPTURE(open_area_scene, mcguire_1500, "cornell_box_mcguire/CornellBox-Original.obj", 1500)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(open_area_scene, staircase, "staircase_bitterli/scene.json", 0)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace
