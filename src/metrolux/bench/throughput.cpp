#include "metrolux/bench/throughput.h"

#include "metrolux/math/frame.h"
#include "metrolux/math/sampling.h"
#include "metrolux/util/error.h"
#include "metrolux/util/rng.h"
#include "metrolux/util/timer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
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

RaycastBenchResult measure_raw_throughput(const TriangleMesh& mesh, const RayCaster& caster, int threads,
                                          size_t rays, uint64_t seed) {
  std::vector<Ray> batch = make_surface_rays(mesh, rays, seed);
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.initialize();
  std::atomic<size_t> hits{0};
  auto cast = [&](size_t begin, size_t end) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, kBlock / 4), [&](const tbb::blocked_range<size_t>& r) {
        size_t local = 0;
        Hit hit;
        for (size_t i = r.begin(); i != r.end(); ++i) local += caster.intersect(batch[i], hit) ? 1 : 0;
        hits += local;
      });
    });
  };
  cast(0, std::min(rays, size_t{20000}));  // warm-up: wakes the workers, touches the BVH
  hits = 0;

  double cpu_start = process_cpu_seconds();
  auto start = std::chrono::steady_clock::now();
  cast(0, rays);
  auto stop = std::chrono::steady_clock::now();
  double cpu_stop = process_cpu_seconds();

  RaycastBenchResult result;
  result.rays = rays;
  result.threads = arena.max_concurrency();
  result.seconds = std::chrono::duration<double>(stop - start).count();
  result.cpu_seconds = cpu_stop - cpu_start;
  result.mrays_per_s = result.seconds > 0 ? double(rays) / result.seconds * 1e-6 : 0;
  result.mrays_per_cpu_s = result.cpu_seconds > 0 ? double(rays) / result.cpu_seconds * 1e-6 : 0;
  result.hit_fraction = rays > 0 ? double(hits.load()) / double(rays) : 0;
  return result;
}

}  // namespace metrolux
