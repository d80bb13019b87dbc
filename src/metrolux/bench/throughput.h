#pragma once
// The raw ray-casting limit: how fast the caster alone answers incoherent closest-hit queries of
// the kind the solver casts (from surface points, cosine-distributed about the normal). Solver
// benchmarks report their own ray rate next to this one, so the ratio shows solver overhead
// (after Embree's `verify` Mrays/s).
#include "metrolux/geometry/mesh.h"
#include "metrolux/raycast/raycaster.h"
#include "metrolux/solver/basic_method.h"
#include "metrolux/util/timer.h"  // process_cpu_seconds

#include <cstdint>
#include <vector>

namespace metrolux {

struct RaycastBenchResult {
  size_t rays = 0;             // rays cast in the timed pass
  int threads = 0;             // concurrency of the task arena
  double seconds = 0;          // wall time of the timed pass only (ray generation excluded)
  double cpu_seconds = 0;      // process CPU time over the same pass (all threads); well below
                               // threads * seconds when the machine is shared with other work
  double mrays_per_s = 0;      // rays / seconds / 1e6
  double mrays_per_cpu_s = 0;  // rays / cpu_seconds / 1e6
  double hit_fraction = 0;     // fraction of rays that hit something
};

// `count` rays from area-uniform random points on the mesh, each leaving a random side of its
// triangle (offset_origin) in a cosine-weighted direction about that side's normal; tfar = inf.
// Deterministic in seed (generated in blocks, block b from Rng(seed, b)). Throws metrolux::Error
// if the mesh has no triangle of positive area.
std::vector<Ray> make_surface_rays(const TriangleMesh& mesh, size_t count, uint64_t seed);

// Generates make_surface_rays(mesh, rays, seed) (untimed), then measure_cast_throughput.
RaycastBenchResult measure_raw_throughput(const TriangleMesh& mesh, const RayCaster& caster, int threads, size_t rays,
                                          uint64_t seed);

// Casts a small untimed warm-up, then times closest-hit casting of all `rays` one at a time
// (RayCaster::intersect) with tbb::parallel_for inside a tbb::task_arena of `threads` (<= 0: all
// cores).
RaycastBenchResult measure_cast_throughput(const RayCaster& caster, const std::vector<Ray>& rays, int threads);

// The solver's own rays: BasicMethod::make_ray of `basic` on uniform points of U (block b of
// points from Rng(seed, b)), `count` of the points that give a ray. These are plain shooting's
// rays and a Metropolis chain's uniform large steps'; a chain's small steps stay near rays like
// them. Empty if `basic` cannot shoot; fewer if under 1 point in 64 gives a ray.
std::vector<Ray> make_solver_rays(const BasicMethod& basic, size_t count, uint64_t seed);

// The solver's mapping alone, without deposits, fold or update: BasicMethod::map_batch over
// `count` uniform points (block b from Rng(seed, b), generated untimed) in a task arena of
// `threads`, timed like measure_cast_throughput; `rays` is what the caster counted (points that
// give no ray cast none), hit_fraction the fraction of points that gave a transfer.
RaycastBenchResult measure_map_throughput(const BasicMethod& basic, int threads, size_t count, uint64_t seed);

}  // namespace metrolux
