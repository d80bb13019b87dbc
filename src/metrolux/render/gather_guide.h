#pragma once
// Gather directions guided by the patch solution (docs/DESIGN.md §8.9). The solution says where
// the reflected light Ld is; the final gather's BRDF-sampled directions do not know it. After
// the solve, the guide learns from the solution itself a small directional distribution of the
// light reaching the visible surfaces, and the gather (render/gather.h) draws a share of its
// directions from it, combined with BRDF sampling by the one-sample balance heuristic: each
// gather ray at a guided point weighs f cos / (c p_guide + (1 - c) p_brdf), so the estimator
// stays unbiased for any guide (the BRDF technique keeps the density > 0 wherever f > 0).
//
// CELLS. A cell is a cube of a grid over the visible points (options.grid cubes along the largest
// extent of their bounds) crossed with the dominant axis of the surface normal (+-x, +-y, +-z):
// one cell holds the nearby points that face about the same way. Its distribution is an
// 8 x 8 histogram over the hemisphere around its axis in the cosine-warped square of
// sample_cosine_hemisphere (u1 = sin^2 theta, u2 = phi / 2 pi: every bin an equal share of the
// projected solid angle), so a uniform histogram is cosine sampling about the axis and a bin's
// weight is the mean radiance arriving through it.
//
// LEARNING. For every cell the pass casts rays_per_cell rays, stratified over the 64 bins (the
// same count per bin, jittered), each from one of the cell's points (in turn) and reads where it
// lands the solution's reflected radiance (SolutionGather::value: Ld plus the lamps' light, no
// emission: the light found straight from emitters is the direct term's, sampled by the emitter
// technique; a miss reads 0). A bin's weight is the mean luminance of its rays (the cell's mean
// if none of its rays left the points' side); a cell whose rays all read 0 guides uniformly.
// The points are the camera's visible points at a grid of pixel centres (at most kMaxPoints),
// only those of exactly diffuse materials (Material::is_exactly_diffuse; the guide leaves glossy
// points to their lobes). Deterministic: cell k draws from Rng(seed, k), cells in key order.
#include "metrolux/render/gather.h"
#include "metrolux/render/surface_point.h"
#include "metrolux/world/world.h"

#include <array>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace metrolux {

struct GatherGuideOptions {
  static constexpr Bound<float> kFractionRange{0.0f, 1.0f, false, true};
  static constexpr Bound<int> kRaysRange{1, 1 << 16};
  float fraction = 0.0f;  // c: the share of gather rays drawn from the guide at guided points (0: off, the
                          // default: docs/RESULTS.md "Gather guided by the solution")
  static constexpr Bound<int> kGridRange{1, 1024};
  int rays_per_cell = 128;  // learning rays per cell
  int grid = 16;            // cells along the largest extent of the visible points' bounds
  int threads = 0;          // 0: all hardware threads (the result does not depend on it)
};

// One cell's directional distribution (see CELLS above).
struct GuideCell {
  static constexpr int kRes = 8, kBins = kRes * kRes;  // bin (i = ring, j = sector): i * kRes + j
  int axis = 0;                                        // 0..5: +x, -x, +y, -y, +z, -z
  std::array<float, kBins> pmf{};                      // bin probabilities, summing to 1
  std::array<float, kRes> ring{};                      // ring totals (the marginal over i)

  // A cell from bin weights >= 0 (all 0 or not finite: uniform).
  static GuideCell from_weights(int axis, const std::array<double, kBins>& weights);
  // A direction (world, unit, in the axis's open hemisphere) for numbers (u1, u2) in [0,1) and its
  // solid-angle density (the drawn bin's: pdf_w(direction) but where rounding puts the direction
  // on a bin's edge); false if the warp lands on the horizon.
  bool sample(float u1, float u2, Vec3& wi_world, float& pdf) const;
  // Solid-angle density of sample() at unit wi_world: (cos/pi) * kBins * pmf of its bin about the
  // axis, 0 outside the axis's hemisphere.
  float pdf_w(Vec3 wi_world) const;
};

// The unit vector of axis 0..5 and the dominant axis of a (nonzero) normal.
Vec3 guide_axis_vector(int axis);
int guide_axis_of(Vec3 n);

struct GatherGuideStats {
  size_t points = 0, cells = 0;
  long long rays = 0;
  double seconds = 0;
};

class GatherGuide {
 public:
  static constexpr size_t kMaxPoints = 1 << 16;

  GatherGuide() = default;
  // Learns the cells of `points` (visible points; those not exactly diffuse are skipped) from
  // `solution` as LEARNING above; casts rays_per_cell rays per cell.
  GatherGuide(const World& world, const SolutionGather& solution, std::span<const SurfacePoint> points,
              const GatherGuideOptions& options, uint64_t seed);

  float fraction() const { return fraction_; }
  // The cell guiding the gather at x: nullptr if x's material is not exactly diffuse, x lies
  // outside every learnt cell, or the guide is off (fraction 0).
  const GuideCell* find(const World& world, const SurfacePoint& x) const;
  const GatherGuideStats& stats() const { return stats_; }

 private:
  uint64_t key_of(Vec3 position, int axis) const;

  float fraction_ = 0;
  Vec3 origin_{0, 0, 0};
  float inv_cell_ = 0;
  std::unordered_map<uint64_t, uint32_t> index_;  // key -> cells_
  std::vector<GuideCell> cells_;
  GatherGuideStats stats_;
};

// The visible points of the camera rays through a grid of pixel centres (every `stride`-th
// pixel in x and y, stride chosen so that at most GatherGuide::kMaxPoints rays are cast), the
// learning points of a GatherGuide.
std::vector<SurfacePoint> guide_points(const World& world, const CameraRays& camera, int width, int height);

}  // namespace metrolux
