// Micro-benchmarks of the solver's hot loop: the basic method's mapping u -> transfer (one ray)
// and a whole Metropolis iteration step (mapping + acceptance + deposits), on the built-in
// cornell box tessellated to 20k patches.
#include "metrolux/scene/builtin.h"
#include "metrolux/solver/basic_method.h"
#include "metrolux/solver/solver.h"
#include "metrolux/util/rng.h"

#include <benchmark/benchmark.h>

namespace metrolux {
namespace {

const World& cornell_world() {
  static World world = [] {
    WorldOptions wo;
    wo.tessellation.target_patches = 20000;
    return World(make_builtin_scene("cornell"), wo);
  }();
  return world;
}

void BM_BasicMethodMap(benchmark::State& bench) {
  const World& world = cornell_world();
  static RadianceState state = [&] {
    SolverOptions o;
    o.rays = 200000;
    return solve(world, o);
  }();
  BasicMethod basic(world, state);
  Rng rng(1, 2);
  for (auto _ : bench) {
    UnitPoint u{rng.uniform_double(), rng.uniform_double(), rng.uniform_double(), rng.uniform_double()};
    benchmark::DoNotOptimize(basic.map(u));
  }
  bench.SetItemsProcessed(bench.iterations());
}
BENCHMARK(BM_BasicMethodMap);

// Whole solver steps on one thread (items = transfer steps), both methods.
void BM_SolverSteps(benchmark::State& bench) {
  const World& world = cornell_world();
  SolverOptions o;
  o.method = bench.range(0) ? SolverMethod::metropolis : SolverMethod::shooting;
  o.rays = 100000;
  o.threads = 1;
  long long steps = 0;
  for (auto _ : bench) {
    SolverStats stats;
    benchmark::DoNotOptimize(solve(world, o, &stats));
    steps += stats.steps;
  }
  bench.SetItemsProcessed(steps);
  bench.SetLabel(o.method == SolverMethod::metropolis ? "metropolis" : "shooting");
}
BENCHMARK(BM_SolverSteps)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace metrolux
