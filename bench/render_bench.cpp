// Reference path tracer throughput on the built-in cornell box (no files needed): one benchmark
// iteration renders a small image (64 x 64) at 4 spp with all threads; items_per_second is camera
// samples (paths) per second, rays_per_sample the mean rays cast per path (closest-hit + shadow).
#include "metrolux/render/path_tracer.h"
#include "metrolux/scene/builtin.h"

#include <benchmark/benchmark.h>

namespace metrolux {
namespace {

const World& cornell() {
  static World world(make_builtin_scene("cornell"));
  return world;
}

void BM_PathTracerCornell(benchmark::State& state) {
  const World& world = cornell();
  PathTracerOptions o;
  o.film.spp = static_cast<int>(state.range(0));
  o.film.threads = static_cast<int>(state.range(1));
  Camera cam = world.scene().camera;
  cam.width = cam.height = 64;
  uint64_t seed = 1;
  for (auto _ : state) {
    o.film.seed = seed++;
    PathTracer pt(world, o);
    FilmResult r = pt.render(cam);
    benchmark::DoNotOptimize(r.image.pixels.data());
  }
  state.SetItemsProcessed(state.iterations() * int64_t{64} * 64 * state.range(0));
}
BENCHMARK(BM_PathTracerCornell)->Args({4, 1})->Args({4, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

// Direct light only (estimate_direct, MIS, 1 sample) at the first hit of each camera ray.
void BM_DirectLightCornell(benchmark::State& state) {
  const World& world = cornell();
  EmitterSampler emitters(world);
  Camera cam = world.scene().camera;
  cam.width = cam.height = 64;
  Rng rng(3);
  int64_t n = 0;
  for (auto _ : state) {
    Ray ray;
    ray.org = cam.eye;
    ray.dir = cam.ray_direction(rng.uniform() * 64, rng.uniform() * 64);
    Hit hit;
    if (world.caster().intersect(ray, hit)) {
      const SurfacePoint x = make_surface_point(world, hit);
      benchmark::DoNotOptimize(estimate_direct(world, emitters, x, -ray.dir, rng, 1));
    }
    ++n;
  }
  state.SetItemsProcessed(n);
}
BENCHMARK(BM_DirectLightCornell);

}  // namespace
}  // namespace metrolux
