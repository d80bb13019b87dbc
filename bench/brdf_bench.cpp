// Micro-benchmarks of the BRDF hot paths (Brdfs::sample, f, rho, pdf) and of building a
// GlossyTable; items/s = calls per second on one thread.
#include "metrolux/material/brdf.h"
#include "metrolux/util/rng.h"

#include <benchmark/benchmark.h>

#include <vector>

namespace {
using namespace metrolux;

Brdfs bench_brdfs(float exponent) {
  Material m;
  m.kd = Rgb(0.4f, 0.3f, 0.2f);
  m.ks = Rgb(0.5f);
  m.exponent = exponent;
  return Brdfs({m});
}

std::vector<Vec3> directions(int count, uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> out;
  for (int i = 0; i < count; ++i) {
    float z = 1e-3f + 0.999f * rng.uniform(), phi = 2 * kPi * rng.uniform(), r = std::sqrt(1 - z * z);
    out.push_back({r * std::cos(phi), r * std::sin(phi), z});
  }
  return out;
}

void BM_BrdfSample(benchmark::State& state) {
  Brdfs b = bench_brdfs(float(state.range(0)));
  std::vector<Vec3> wi = directions(1024, 1);
  Rng rng(2);
  size_t i = 0;
  for (auto _ : state) {
    Brdfs::Sample s;
    bool ok = b.sample(0, wi[i++ & 1023], rng.uniform(), rng.uniform(), rng.uniform(), s);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BrdfSample)->Arg(10)->Arg(1000);

void BM_BrdfF(benchmark::State& state) {
  Brdfs b = bench_brdfs(float(state.range(0)));
  std::vector<Vec3> wi = directions(1024, 3), wo = directions(1024, 4);
  size_t i = 0;
  for (auto _ : state) {
    Rgb f = b.f(0, wi[i & 1023], wo[(i * 7) & 1023]);
    ++i;
    benchmark::DoNotOptimize(f);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BrdfF)->Arg(10)->Arg(1000);

void BM_BrdfPdf(benchmark::State& state) {
  Brdfs b = bench_brdfs(float(state.range(0)));
  std::vector<Vec3> wi = directions(1024, 5), wo = directions(1024, 6);
  size_t i = 0;
  for (auto _ : state) {
    float p = b.pdf(0, wi[i & 1023], wo[(i * 7) & 1023]);
    ++i;
    benchmark::DoNotOptimize(p);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BrdfPdf)->Arg(10)->Arg(1000);

void BM_BrdfRho(benchmark::State& state) {
  Brdfs b = bench_brdfs(100);
  std::vector<Vec3> wi = directions(1024, 7);
  size_t i = 0;
  for (auto _ : state) {
    Rgb r = b.rho(0, wi[i++ & 1023].z);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BrdfRho);

void BM_GlossyTableBuild(benchmark::State& state) {
  for (auto _ : state) {
    GlossyTable t(float(state.range(0)));
    benchmark::DoNotOptimize(t);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GlossyTableBuild)->Arg(1)->Arg(100)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace
