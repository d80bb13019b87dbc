#include "metrolux/bench/throughput.h"

#include "metrolux/math/frame.h"
#include "metrolux/math/sampling.h"
#include "metrolux/raycast/ray_counter.h"
#include "metrolux/solver/metropolis_chain.h"
#include "metrolux/util/error.h"
#include "metrolux/util/rng.h"
#include "metrolux/util/timer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <ctime>

namespace metrolux {
namespace {
constexpr size_t kBlock = 4096;  // rays per generation / casting task
}  // namespace

std::vector<Ray> make_surface_rays(const TriangleMesh& mesh, size_t count, uint64_t seed) {
  // Cumulative area for area-proportional triangle choice.
  std::vector<double> cdf(mesh.triangle_count());
  double sum = 0;
  for (size_t i = 0; i < mesh.triangle_count(); ++i) cdf[i] = (sum += mesh.area(i));
  if (!(sum > 0)) fail("make_surface_rays: the mesh has no triangle of positive area");
  float scale = bounds_of(mesh).diagonal();

  std::vector<Ray> rays(count);
  size_t blocks = (count + kBlock - 1) / kBlock;
  tbb::parallel_for(size_t{0}, blocks, [&](size_t b) {
    Rng rng(seed, b);
    for (size_t i = b * kBlock; i < std::min(count, (b + 1) * kBlock); ++i) {
      double target = rng.uniform_double() * sum;
      auto tri = static_cast<size_t>(std::upper_bound(cdf.begin(), cdf.end(), target) - cdf.begin());
      tri = std::min(tri, cdf.size() - 1);
      while (mesh.area(tri) <= 0) tri = (tri + 1) % cdf.size();  // never picked by the cdf, but be safe
      auto [b1, b2] = sample_uniform_triangle(rng.uniform(), rng.uniform());
      Vec3 p = mesh.vertex(tri, 0) * (1 - b1 - b2) + mesh.vertex(tri, 1) * b1 + mesh.vertex(tri, 2) * b2;
      Vec3 n = normalize(mesh.cross_normal(tri));
      if (rng.uniform() < 0.5f) n = -n;
      Vec3 dir = Frame(n).to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform()));
      rays[i] = Ray{offset_origin(p, n, dir, scale), dir};
    }
  });
  return rays;
}

RaycastBenchResult measure_raw_throughput(const TriangleMesh& mesh, const RayCaster& caster, int threads, size_t rays,
                                          uint64_t seed) {
  return measure_cast_throughput(caster, make_surface_rays(mesh, rays, seed), threads);
}

namespace {

// Runs work(begin, end) over [0, n) in blocks inside an arena of `threads`: an untimed warm-up
// over the first 20000 items, then the timed pass over all of them. work returns how many of
// its items hit (or mapped); the result has the timed pass's wall and CPU seconds, its rays (n
// if every item is a ray, else what the caster counted, ray_counter.h) and the fraction of its
// items that hit.
template <typename Work>
RaycastBenchResult timed_pass(size_t n, int threads, bool items_are_rays, Work&& work) {
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.initialize();
  std::atomic<size_t> hits{0};
  auto run = [&](size_t end) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, end, kBlock / 4),
                        [&](const tbb::blocked_range<size_t>& r) { hits += work(r.begin(), r.end()); });
    });
  };
  run(std::min(n, size_t{20000}));
  hits = 0;
  const uint64_t rays_before = total_rays_cast();
  const double cpu_start = process_cpu_seconds();
  const auto start = std::chrono::steady_clock::now();
  run(n);
  const auto stop = std::chrono::steady_clock::now();
  const double cpu_stop = process_cpu_seconds();
  RaycastBenchResult r;
  r.rays = items_are_rays ? n : static_cast<size_t>(total_rays_cast() - rays_before);
  r.threads = arena.max_concurrency();
  r.seconds = std::chrono::duration<double>(stop - start).count();
  r.cpu_seconds = cpu_stop - cpu_start;
  r.mrays_per_s = r.seconds > 0 ? double(r.rays) / r.seconds * 1e-6 : 0;
  r.mrays_per_cpu_s = r.cpu_seconds > 0 ? double(r.rays) / r.cpu_seconds * 1e-6 : 0;
  r.hit_fraction = n > 0 ? double(hits.load()) / double(n) : 0;
  return r;
}

}  // namespace

RaycastBenchResult measure_cast_throughput(const RayCaster& caster, const std::vector<Ray>& rays, int threads) {
  return timed_pass(rays.size(), threads, true, [&](size_t begin, size_t end) {
    size_t hits = 0;
    Hit hit;
    for (size_t i = begin; i != end; ++i) hits += caster.intersect(rays[i], hit) ? 1 : 0;
    return hits;
  });
}

std::vector<Ray> make_solver_rays(const BasicMethod& basic, size_t count, uint64_t seed) {
  std::vector<Ray> rays;
  if (!basic.can_shoot()) return rays;
  rays.reserve(count);
  // Points that give no ray (buried parts) are skipped; a mapping where almost none give one
  // stops at 64 draws per ray asked for.
  const uint64_t max_blocks = (64 * count + kBlock - 1) / kBlock;
  for (uint64_t b = 0; rays.size() < count && b < max_blocks; ++b) {
    Rng rng(seed, b);
    for (size_t i = 0; i < kBlock && rays.size() < count; ++i) {
      TransferRay r;
      if (basic.make_ray(uniform_point(rng), r)) rays.push_back(r.ray);
    }
  }
  return rays;
}

RaycastBenchResult measure_map_throughput(const BasicMethod& basic, int threads, size_t count, uint64_t seed) {
  std::vector<UnitPoint> points(count);
  tbb::parallel_for(size_t{0}, (count + kBlock - 1) / kBlock, [&](size_t b) {
    Rng rng(seed, b);
    for (size_t i = b * kBlock; i < std::min(count, (b + 1) * kBlock); ++i) points[i] = uniform_point(rng);
  });
  return timed_pass(count, threads, false, [&](size_t begin, size_t end) {
    std::array<Transfer, BasicMethod::kBatch> t;
    size_t valid = 0;
    for (size_t i = begin; i < end; i += BasicMethod::kBatch) {
      const size_t n = std::min(BasicMethod::kBatch, end - i);
      basic.map_batch(std::span<const UnitPoint>(points.data() + i, n), std::span<Transfer>(t.data(), n));
      for (size_t k = 0; k < n; ++k) valid += t[k].valid ? 1 : 0;
    }
    return valid;
  });
}

}  // namespace metrolux
