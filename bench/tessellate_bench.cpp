// Tessellation throughput: the built-in scenes refined to 100k patches (conforming LEPP
// bisection, geometry/tessellate.cpp), and the Morton reorder alone.
#include "metrolux/geometry/tessellate.h"
#include "metrolux/scene/builtin.h"

#include <benchmark/benchmark.h>

namespace {

void tessellate_builtin(benchmark::State& state, const char* name) {
  const metrolux::Scene scene = metrolux::make_builtin_scene(name);
  metrolux::TessellationOptions options;
  options.target_patches = state.range(0);
  size_t patches = 0;
  for (auto _ : state) {
    metrolux::TriangleMesh mesh = scene.mesh;
    patches = metrolux::tessellate(mesh, options).patches;
    benchmark::DoNotOptimize(mesh.triangles.data());
  }
  state.counters["patches"] = static_cast<double>(patches);
}
BENCHMARK_CAPTURE(tessellate_builtin, cornell, "cornell")->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(tessellate_builtin, room, "room")->Arg(100000)->Unit(benchmark::kMillisecond);

void morton_room(benchmark::State& state) {
  const metrolux::Scene scene = metrolux::make_builtin_scene("room");
  for (auto _ : state) {
    metrolux::TriangleMesh mesh = scene.mesh;
    metrolux::morton_reorder(mesh);
    benchmark::DoNotOptimize(mesh.triangles.data());
  }
}
BENCHMARK(morton_room)->Unit(benchmark::kMillisecond);

}  // namespace
