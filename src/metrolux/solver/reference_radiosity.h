#pragma once
// Deterministic patch-radiosity reference for small diffuse scenes (docs/DESIGN.md
// §11.2, the deterministic reference): the exact piecewise-constant solution B of
//     B_s = Le_s + kd_s * sum_t F_st B_t          (per channel, per patch side s)
// where F_st, the form factor from side s to side t, is estimated as the fraction of
// cosine-distributed rays, leaving stratified uniform points of s, that first hit side t
// (side_index of the hit patch and Hit.front). Rays that escape count toward no side. At contacts
// (World::open_area) only the open parts of the sides count: points in buried cells are skipped
// and hits on buried cells count toward no side, so B_s is the mean over s's open part, as in
// the solver. The glossy
// part of a material (ks) is ignored, with a warning: the reference is for diffuse scenes.
//
// The result is a deterministic function of (world, rays_per_side, seed): side s uses
// Rng(seed, s) only, whatever the thread count.
#include "metrolux/geometry/barycentric.h"
#include "metrolux/world/world.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace metrolux {

struct RadiosityReference {
  std::vector<Rgb> radiance;   // per side_index: Le + reflected (outgoing radiance, diffuse)
  std::vector<Rgb> reflected;  // per side_index: kd * sum_t F_st B_t
  std::vector<float> escaped;  // per side_index: fraction of its rays that hit nothing (or a buried cell)
  // per side_index: standard error of `reflected` from that side's own rays (kd times the
  // standard deviation over its rays of the radiance B of the side each ray lands on, 0 if it
  // escapes, over sqrt(rays)), at the converged B. It ignores the (smaller, averaged) noise
  // inherited through the other sides' B; for a small light it is the dominant error.
  std::vector<Rgb> reflected_std_error;
  int iterations = 0;     // Gauss-Seidel sweeps done
  double max_change = 0;  // largest |B_new - B_old| in the last sweep
};

struct RadiosityOptions {
  int rays_per_side = 4096;  // rounded up to a square for the stratification of the points
  uint64_t seed = 1;
  double tolerance = 1e-10;  // stop when a sweep changes no B by more than this (absolute)
  int max_iterations = 100000;
  int threads = 0;  // 0: all hardware threads
};

RadiosityReference solve_reference_radiosity(const World& world, const RadiosityOptions& options = {});
inline RadiosityReference solve_reference_radiosity(const World& world, int rays_per_side, uint64_t seed) {
  RadiosityOptions o;
  o.rays_per_side = rays_per_side;
  o.seed = seed;
  return solve_reference_radiosity(world, o);
}

}  // namespace metrolux
