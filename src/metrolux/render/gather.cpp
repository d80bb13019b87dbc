#include "metrolux/render/gather.h"

#include "metrolux/render/gather_guide.h"

#include "metrolux/math/sampling.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>

namespace metrolux {

SolutionGather::SolutionGather(const World& world, const RadianceState& state, const SmoothVertices& smooth,
                               float short_factor)
    : world_(&world) {
  const size_t n = world.patch_count();
  std::vector<Rgb> front(n), back(n);
  min_distance_.resize(n);
  for (size_t p = 0; p < n; ++p) {
    // Ld and the lamps' direct light the side reflects (World::point_direct, docs/DESIGN.md §2.7).
    front[p] = state.side(side_index(p, true)).Ld + world.point_direct(side_index(p, true));
    back[p] = state.side(side_index(p, false)).Ld + world.point_direct(side_index(p, false));
    // A glossy patch, or one whose exact material is not diffuse (glass, metal: the solution
    // holds only its fit), is never trusted: no distance reaches +infinity.
    min_distance_[p] = !world.material(p).is_exactly_diffuse() ? std::numeric_limits<float>::infinity()
                                                               : short_factor * std::sqrt(world.patch_area(p));
  }
  reflected_.smooth = smooth;
  reflected_.front = average_to_vertices(world.mesh(), smooth, front, world.open_areas(true));
  reflected_.back = average_to_vertices(world.mesh(), smooth, back, world.open_areas(false));
}

bool SolutionGather::trusted(size_t patch, float distance) const { return distance >= min_distance_[patch]; }

bool SolutionGather::stop(const SurfaceHit& y, Vec3 /*wo*/, float distance, Rgb& reflected) const {
  if (!trusted(y.patch, distance)) return false;
  reflected = value(y);
  return true;
}

Rgb SolutionGather::value(const SurfaceHit& y) const {
  // The patch's light at the point, scaled by the point's albedo over the patch's (its texture's
  // texel against its mean over the patch; exact for a diffuse patch lit uniformly).
  Rgb v = reflected_.at(y.patch, y.front, y.b1, y.b2);
  if (world_->textures().textured()) v *= world_->textures().albedo_ratio(y.patch, y.b1, y.b2, y.distance);
  // Non-negative already (see the header); the max only guards against a state built by hand.
  const Rgb reflected{std::max(0.0f, v.r), std::max(0.0f, v.g), std::max(0.0f, v.b)};
  return is_finite(reflected) ? reflected : Rgb{0.0f};
}

namespace {
// A gather direction at a guided point x (gather_reflected_radiance's `guide`): s as sample_brdf
// fills it (s.pdf_w the BRDF's density of the direction, for the emitter MIS weight) and `pdf`
// the density it was drawn with, the mixture's c p_cell + (1 - c) p_brdf (a delta lobe's
// (1 - c) times its probability). False if no direction was made or f is 0 there.
bool sample_guided(const World& world, const SurfacePoint& x, Vec3 wo_world, const GuideCell& cell, float c,
                   const std::array<float, 3>& u, BrdfSampleWorld& s, float& pdf) {
  if (u[0] < c) {
    float p_cell = 0;
    if (!cell.sample(u[1], u[2], s.wi_world, p_cell)) return false;
    s.f = eval_brdf_pdf(world, x, s.wi_world, wo_world, &s.cos_i, &s.pdf_w);
    if (is_black(s.f) || !(s.cos_i > 0)) return false;
    s.delta = false;
    s.transmitted = dot(s.wi_world, x.ng) < 0;
    pdf = c * p_cell + (1.0f - c) * s.pdf_w;
    return pdf > 0;
  }
  const float u_select = std::min((u[0] - c) / (1.0f - c), 0x1.fffffep-1f);
  if (!sample_brdf(world, x, wo_world, u_select, u[1], u[2], s)) return false;
  pdf = s.delta ? (1.0f - c) * s.pdf_w : c * cell.pdf_w(s.wi_world) + (1.0f - c) * s.pdf_w;
  return pdf > 0;
}
}  // namespace

void GatherWave::reset(const PathTracer& tracer, const PathStop* stop, int n, bool breadth_first,
                       const GatherGuide* guide) {
  tracer_ = &tracer;
  stop_ = stop;
  guide_ = guide && guide->fraction() > 0 ? guide : nullptr;
  n_ = std::max(1, n);
  breadth_first_ = breadth_first;
  paths_.reset(tracer, stop);
  path_rng_.clear();
  points_.clear();
  gather_.clear();
  rays_.clear();
  shadows_.clear();
}

size_t GatherWave::add(const SurfacePoint& x, Vec3 wo_world, Rng& rng, const PixelSequence* seq) {
  const World& world = tracer_->world();
  const EmitterSampler& emitters = tracer_->emitters();
  const int n = n_;
  Point p;
  p.position = x.position;
  {
    // With seq 3D: the side's choice and the point on it. (Reusing one number for both, the
    // rescaled choice as u1, spoils a Kronecker lattice: measured worse than independent numbers.)
    Ray shadow;
    bool counts = false;
    if (seq) {
      const auto u = seq->point<3>(kSeqEmitterSample);
      counts = !emitters.empty() && emitter_sample_unshadowed(world, x, wo_world, emitters.sample(u[0], u[1], u[2]),
                                                              /*mis=*/true, p.direct, shadow);
    } else {
      counts = emitter_sample_unshadowed(world, emitters, x, wo_world, rng, /*mis=*/true, p.direct, shadow);
    }
    if (counts)
      p.shadow = shadows_.add(shadow);
    else
      p.direct = Rgb{0.0f};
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
  auto stratum = [&](int index, float jitter, float count) {
    return std::min((static_cast<float>(index) + jitter) / count, 0x1.fffffep-1f);
  };
  const std::array<float, 3> gather_shift = seq ? seq->shift<3>(kSeqGatherRays) : std::array<float, 3>{};
  // The BRDF sample's numbers of gather ray k (its lobe choice and direction).
  auto numbers = [&](int k) -> std::array<float, 3> {
    if (seq)  // consecutive points of the pixel's sequence: spread within and across samples
      // = seq->point<3>(kSeqGatherRays, n, k), the shift drawn once for the n rays
      return Kronecker<3>::point(seq->stream_index() * static_cast<uint64_t>(n) + static_cast<uint64_t>(k),
                                 gather_shift);
    const float j_select = rng.uniform(), j1 = rng.uniform(), j2 = rng.uniform();
    if (n == 1) return {j_select, j1, j2};
    const float u_select = stratum(perm_select[k], j_select, static_cast<float>(n));
    if (square)
      return {u_select, stratum(k % grid, j1, static_cast<float>(grid)),
              stratum(k / grid, j2, static_cast<float>(grid))};
    return {u_select, stratum(k, j1, static_cast<float>(n)), stratum(perm_rook[k], j2, static_cast<float>(n))};
  };
  p.ray_begin = static_cast<uint32_t>(gather_.size());
  const GuideCell* cell = guide_ ? guide_->find(world, x) : nullptr;
  for (int k = 0; k < n; ++k) {
    const auto u = numbers(k);
    BrdfSampleWorld s;
    float pdf = 0;  // the density the direction was drawn with (the mixture's at a guided point)
    if (cell ? !sample_guided(world, x, wo_world, *cell, guide_->fraction(), u, s, pdf)
             : !sample_brdf(world, x, wo_world, u[0], u[1], u[2], s))
      continue;
    if (!cell) pdf = s.pdf_w;
    const Rgb beta = s.f * (s.cos_i / pdf);
    if (is_black(beta) || !is_finite(beta)) continue;
    gather_.push_back({s.wi_world, s.pdf_w, beta, s.delta, solution_carries(world, x, s)});
    rays_.push_back(spawn_ray(world, x, s.wi_world));
  }
  p.ray_end = static_cast<uint32_t>(gather_.size());
  points_.push_back(p);
  return points_.size() - 1;
}

void GatherWave::cast(Rng& rng) {
  const World& world = tracer_->world();
  const EmitterSampler& emitters = tracer_->emitters();
  hits_.assign(rays_.size(), Hit{});
  intersect_incoherent(world.caster(), rays_, hits_);
  if (breadth_first_) path_rng_.reserve(gather_.size());  // no reallocation: paths_ points into it
  for (Point& p : points_) {
    for (uint32_t j = p.ray_begin; j < p.ray_end; ++j) {
      const Hit& hit = hits_[j];
      if (!hit.valid()) continue;
      GatherRay& g = gather_[j];
      const Rgb Le = emitted_radiance(world, hit, g.wi_world);
      if (!is_black(Le)) {
        const float w =
            g.delta ? 1.0f : power_heuristic(g.pdf_w, emitter_pdf_w(world, emitters, p.position, hit, g.wi_world));
        p.direct_found += g.beta * Le * w;
      }
      const SurfaceHit y = surface_hit_indirect(hit);
      g.stopped = stop_ && g.may_stop && stop_->stop(y, -g.wi_world, hit.t, g.known);
      if (g.stopped) continue;
      Rng* path_rng = &rng;
      if (breadth_first_) {
        path_rng_.push_back(path_stream(rng));
        path_rng = &path_rng_.back();
      }
      g.path = static_cast<uint32_t>(paths_.add(make_surface_point(world, y), -g.wi_world, path_rng,
                                                /*include_emission=*/false, g.may_stop));
      if (!breadth_first_) paths_.trace();
    }
  }
  if (breadth_first_) paths_.trace();
  shadows_.cast(world.caster());
  paths_.cast_shadows();
}

Rgb GatherWave::reflected(size_t point, Rgb* direct_out) const {
  const Point& p = points_[point];
  const Rgb direct = shadows_.free(p.shadow) ? p.direct : Rgb{0.0f};
  Rgb indirect{0.0f};
  for (uint32_t j = p.ray_begin; j < p.ray_end; ++j) {
    if (!hits_[j].valid()) continue;
    const GatherRay& g = gather_[j];
    const Rgb reflected = g.stopped ? g.known : paths_.radiance(g.path);
    indirect += g.beta * reflected;
  }
  const float inv_n = 1.0f / static_cast<float>(n_);
  if (direct_out) *direct_out = direct + p.direct_found * inv_n;
  return direct + (p.direct_found + indirect) * inv_n;
}

Rgb gather_reflected_radiance(const PathTracer& tracer, const PathStop* stop, const SurfacePoint& x, Vec3 wo_world,
                              int n, Rng& rng, Rgb* direct_out, const PixelSequence* seq, const GatherGuide* guide) {
  GatherWave wave;
  wave.reset(tracer, stop, n, false, guide);
  const size_t i = wave.add(x, wo_world, rng, seq);
  wave.cast(rng);
  return wave.reflected(i, direct_out);
}

}  // namespace metrolux
