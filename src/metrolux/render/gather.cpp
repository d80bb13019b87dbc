#include "metrolux/render/gather.h"

#include "metrolux/math/sampling.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace metrolux {

SolutionGather::SolutionGather(const World& world, const RadianceState& state, const SmoothVertices& smooth,
                               float short_factor)
    : world_(&world) {
  const size_t n = world.patch_count();
  std::vector<Rgb> front(n), back(n);
  min_distance_.resize(n);
  diffuse_.resize(n);
  for (size_t p = 0; p < n; ++p) {
    front[p] = state.side(side_index(p, true)).Ld;
    back[p] = state.side(side_index(p, false)).Ld;
    min_distance_[p] = short_factor * std::sqrt(world.patch(p).area);
    diffuse_[p] = world.material(p).is_glossy() ? 0 : 1;
  }
  reflected_.smooth = smooth;
  reflected_.front = average_to_vertices(world.mesh(), smooth, front, world.open_areas(true));
  reflected_.back = average_to_vertices(world.mesh(), smooth, back, world.open_areas(false));
}

bool SolutionGather::trusted(size_t patch, float distance) const {
  return diffuse_[patch] != 0 && distance >= min_distance_[patch];
}

bool SolutionGather::stop(const SurfaceHit& y, Vec3 /*wo*/, float distance, Rgb& reflected) const {
  if (!trusted(y.patch, distance)) return false;
  const Rgb v = reflected_.at(y.patch, y.front, y.b1, y.b2);
  // Non-negative already (see the header); the max only guards against a state built by hand.
  reflected = Rgb{std::max(0.0f, v.r), std::max(0.0f, v.g), std::max(0.0f, v.b)};
  if (!is_finite(reflected)) reflected = Rgb{0.0f};
  return true;
}

Rgb gather_reflected_radiance(const PathTracer& tracer, const PathStop* stop, const SurfacePoint& x, Vec3 wo_world,
                              int n, Rng& rng, Rgb* direct_out, const PixelSequence* seq) {
  const World& world = tracer.world();
  const EmitterSampler& emitters = tracer.emitters();
  n = std::max(1, n);
  Rgb direct{0.0f};
  if (seq) {
    // 3D: the side's choice and the point on it. (Reusing one number for both, the rescaled
    // choice as u1, spoils a Kronecker lattice: measured worse than independent numbers.)
    const auto u = seq->point<3>(kSeqEmitterSample);
    if (!emitters.empty())
      direct = emitter_sample_contribution(world, emitters, x, wo_world, emitters.sample(u[0], u[1], u[2]),
                                           /*mis=*/true);
  } else {
    direct = emitter_sample_contribution(world, emitters, x, wo_world, rng, /*mis=*/true);
  }

  const int grid = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
  const bool square = grid * grid == n;
  // Small fixed arrays: n is bounded by ImagePassOptions::kMaxGatherRays, but the common case
  // (a few rays) must not allocate per camera sample.
  constexpr int kInline = 16;
  int inline_select[kInline], inline_rook[kInline];
  std::vector<int> heap_select, heap_rook;
  int* perm_select = inline_select;
  int* perm_rook = inline_rook;
  if (n > kInline) {
    heap_select.resize(static_cast<size_t>(n));
    heap_rook.resize(static_cast<size_t>(n));
    perm_select = heap_select.data();
    perm_rook = heap_rook.data();
  }
  auto shuffle = [&](int* perm) {
    std::iota(perm, perm + n, 0);
    for (int i = n - 1; i > 0; --i) std::swap(perm[i], perm[rng.uniform_int(static_cast<uint32_t>(i + 1))]);
  };
  if (n > 1 && !seq) {
    shuffle(perm_select);
    if (!square) shuffle(perm_rook);
  }
  const float inv_n = 1.0f / static_cast<float>(n);
  auto stratum = [&](int index, float jitter, float count) {
    return std::min((static_cast<float>(index) + jitter) / count, 0x1.fffffep-1f);
  };

  Rgb indirect{0.0f}, direct_found{0.0f};  // direct_found: MIS-weighted emission the BRDF rays hit
  const std::array<float, 3> gather_shift = seq ? seq->shift<3>(kSeqGatherRays) : std::array<float, 3>{};
  for (int k = 0; k < n; ++k) {
    float u_select, u1, u2;
    if (seq) {  // consecutive points of the pixel's sequence: spread within and across samples
      // = seq->point<3>(kSeqGatherRays, n, k), the shift drawn once for the n rays
      const auto u = Kronecker<3>::point(seq->stream_index() * static_cast<uint64_t>(n) + static_cast<uint64_t>(k), gather_shift);
      u_select = u[0];
      u1 = u[1];
      u2 = u[2];
    } else {
      const float j_select = rng.uniform(), j1 = rng.uniform(), j2 = rng.uniform();
      u_select = n > 1 ? stratum(perm_select[k], j_select, static_cast<float>(n)) : j_select;
      u1 = j1;
      u2 = j2;
      if (n > 1 && square) {
        u1 = stratum(k % grid, j1, static_cast<float>(grid));
        u2 = stratum(k / grid, j2, static_cast<float>(grid));
      } else if (n > 1) {
        u1 = stratum(k, j1, static_cast<float>(n));
        u2 = stratum(perm_rook[k], j2, static_cast<float>(n));
      }
    }
    BrdfSampleWorld s;
    if (!sample_brdf(world, x, wo_world, u_select, u1, u2, s)) continue;
    const Rgb beta = s.f * (s.cos_i / s.pdf_w);
    if (is_black(beta) || !is_finite(beta)) continue;
    Hit hit;
    if (!world.caster().intersect(spawn_ray(world, x, s.wi_world), hit)) continue;
    const Rgb Le = emitted_radiance(world, hit.prim, hit.front);
    if (!is_black(Le)) {
      const float w = power_heuristic(s.pdf_w, emitter_pdf_w(world, emitters, x.position, hit));
      direct_found += beta * Le * w;
    }
    const SurfaceHit y = surface_hit(hit);
    Rgb reflected;
    if (!stop || !stop->stop(y, -s.wi_world, hit.t, reflected))
      reflected = tracer.outgoing_radiance(make_surface_point(world, y), -s.wi_world, rng, /*include_emission=*/false,
                                           stop);
    indirect += beta * reflected;
  }
  if (direct_out) *direct_out = direct + direct_found * inv_n;
  return direct + (direct_found + indirect) * inv_n;
}

}  // namespace metrolux
