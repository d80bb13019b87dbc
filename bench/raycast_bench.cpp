// Closest-hit and occlusion throughput of the Embree caster on incoherent rays (surface points,
// cosine directions: make_surface_rays) over the procedural mesh — no files needed.
// items_per_second is rays per second; with ->Threads(2) the caster is shared by both threads.
#include "metrolux/bench/procedural_mesh.h"
#include "metrolux/raycast/raycaster.h"
#include "metrolux/bench/throughput.h"

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <mutex>
#include <vector>

namespace metrolux {
namespace {

struct Fixture {
  TriangleMesh mesh;
  std::unique_ptr<RayCaster> caster;
  std::vector<Ray> rays;
};

// One fixture per mesh size, built on first use and shared by all threads of a benchmark.
const Fixture& fixture(size_t triangles) {
  static std::mutex mutex;
  static std::map<size_t, std::unique_ptr<Fixture>> cache;
  std::lock_guard lock(mutex);
  auto& slot = cache[triangles];
  if (!slot) {
    slot = std::make_unique<Fixture>();
    slot->mesh = make_procedural_mesh(triangles, 1);
    slot->caster = make_embree_caster(slot->mesh);
    slot->rays = make_surface_rays(slot->mesh, size_t{1} << 18, 2);
  }
  return *slot;
}

void BM_EmbreeClosestHit(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<size_t>(state.range(0)));
  size_t i = static_cast<size_t>(state.thread_index()) * 7919, hits = 0;
  Hit hit;
  for (auto _ : state) {
    hits += f.caster->intersect(f.rays[i++ & (f.rays.size() - 1)], hit);
    benchmark::DoNotOptimize(hit);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["hit_fraction"] =
      benchmark::Counter(double(hits) / double(state.iterations()), benchmark::Counter::kAvgThreads);
  state.counters["triangles"] = benchmark::Counter(double(f.mesh.triangle_count()), benchmark::Counter::kAvgThreads);
}

void BM_EmbreeOccluded(benchmark::State& state) {
  const Fixture& f = fixture(static_cast<size_t>(state.range(0)));
  size_t i = static_cast<size_t>(state.thread_index()) * 7919;
  for (auto _ : state) {
    Ray ray = f.rays[i++ & (f.rays.size() - 1)];
    ray.tfar = 0.5f;  // shadow rays of bounded length, as toward a light sample
    benchmark::DoNotOptimize(f.caster->occluded(ray));
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_EmbreeClosestHit)->Arg(25000)->Arg(250000)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(BM_EmbreeOccluded)->Arg(25000)->Threads(1)->Threads(2)->UseRealTime();

}  // namespace
}  // namespace metrolux
