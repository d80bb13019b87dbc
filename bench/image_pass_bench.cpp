// The image pass (render/image_pass.h) per pixel on the built-in Cornell box at 64x64, spp 4,
// 1 direct sample pair per camera sample, one thread and two:
//   BM_ImagePassFirstCompose  a fresh pass: direct film + diffuse-indirect film + glossy;
//   BM_ImagePassCompose       a later (progressive) compose: direct cached, indirect re-rendered;
//   BM_ImagePassOnIteration   the per-iteration glossy snapshot draws (Cornell box with a glossy
//                             floor, 4 slots per glossy side), items = snapshot entries.
// items_per_second is pixels (or snapshot entries) per second.
#include "metrolux/render/image_pass.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/solver/solver.h"

#include <benchmark/benchmark.h>

#include <memory>
#include <mutex>

namespace metrolux {
namespace {

struct Fixture {
  std::unique_ptr<World> world;
  std::unique_ptr<RadianceState> state;
  Camera camera;
};

Scene glossy_floor_cornell() {
  Scene s = make_builtin_scene("cornell");
  const auto glossy = static_cast<uint32_t>(s.materials.size());
  s.materials.push_back({.name = "glossy", .kd = Rgb{0.2f}, .ks = Rgb{0.6f}, .exponent = 40.0f});
  for (size_t t = 0; t < s.mesh.triangles.size(); ++t) {
    const auto& tri = s.mesh.triangles[t];
    if (s.mesh.positions[tri[0]].y < 1 && s.mesh.positions[tri[1]].y < 1 && s.mesh.positions[tri[2]].y < 1)
      s.mesh.material_ids[t] = glossy;
  }
  return s;
}

const Fixture& fixture(bool glossy) {
  static std::mutex mutex;
  static std::unique_ptr<Fixture> cache[2];
  std::lock_guard lock(mutex);
  auto& f = cache[glossy ? 1 : 0];
  if (!f) {
    f = std::make_unique<Fixture>();
    WorldOptions wo;
    wo.tessellation.target_patches = 1500;
    f->world = std::make_unique<World>(glossy ? glossy_floor_cornell() : make_builtin_scene("cornell"), wo);
    SolverOptions so;
    so.rays = 300'000;
    f->state = std::make_unique<RadianceState>(solve(*f->world, so));
    f->camera = f->world->scene().camera;
    f->camera.width = f->camera.height = 64;
  }
  return *f;
}

ImagePassOptions options(int threads) {
  ImagePassOptions o;
  o.spp = 4;
  o.direct_samples = 1;
  o.glossy_spp = 4;
  o.threads = threads;
  return o;
}

void BM_ImagePassFirstCompose(benchmark::State& state) {
  const Fixture& f = fixture(false);
  for (auto _ : state) {
    ImagePass pass(*f.world, f.camera, options(static_cast<int>(state.range(0))));
    benchmark::DoNotOptimize(pass.compose(*f.state).pixels.data());
  }
  state.SetItemsProcessed(state.iterations() * f.camera.width * f.camera.height);
}
BENCHMARK(BM_ImagePassFirstCompose)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ImagePassCompose(benchmark::State& state) {
  const Fixture& f = fixture(false);
  ImagePass pass(*f.world, f.camera, options(static_cast<int>(state.range(0))));
  pass.compose(*f.state);  // fills the direct cache
  for (auto _ : state) benchmark::DoNotOptimize(pass.compose(*f.state).pixels.data());
  state.SetItemsProcessed(state.iterations() * f.camera.width * f.camera.height);
}
BENCHMARK(BM_ImagePassCompose)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ImagePassOnIteration(benchmark::State& state) {
  const Fixture& f = fixture(true);
  ImagePass pass(*f.world, f.camera, options(static_cast<int>(state.range(0))));
  IterationStats is;
  is.steps = 16384;
  for (auto _ : state) pass.on_iteration(*f.state, is);
  state.SetItemsProcessed(state.iterations() * static_cast<long long>(pass.glossy_sample_count()));
  state.counters["snapshot_entries"] = static_cast<double>(pass.glossy_sample_count());
}
BENCHMARK(BM_ImagePassOnIteration)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace metrolux
