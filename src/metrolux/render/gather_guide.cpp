#include "metrolux/render/gather_guide.h"

#include "metrolux/math/sampling.h"
#include "metrolux/render/primary_wave.h"
#include "metrolux/util/timer.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

namespace metrolux {

Vec3 guide_axis_vector(int axis) {
  Vec3 v{0, 0, 0};
  const float s = (axis & 1) ? -1.0f : 1.0f;
  if (axis / 2 == 0)
    v.x = s;
  else if (axis / 2 == 1)
    v.y = s;
  else
    v.z = s;
  return v;
}

int guide_axis_of(Vec3 n) {
  const float ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  if (ax >= ay && ax >= az) return n.x >= 0 ? 0 : 1;
  if (ay >= az) return n.y >= 0 ? 2 : 3;
  return n.z >= 0 ? 4 : 5;
}

GuideCell GuideCell::from_weights(int axis, const std::array<double, kBins>& weights) {
  GuideCell c;
  c.axis = axis;
  double total = 0;
  for (double w : weights) total += (w > 0 && std::isfinite(w)) ? w : 0.0;
  for (int b = 0; b < kBins; ++b) {
    const double w = weights[static_cast<size_t>(b)];
    c.pmf[static_cast<size_t>(b)] = total > 0 && std::isfinite(total)
                                        ? static_cast<float>((w > 0 && std::isfinite(w) ? w : 0.0) / total)
                                        : 1.0f / kBins;
  }
  for (int i = 0; i < kRes; ++i) {
    float s = 0;
    for (int j = 0; j < kRes; ++j) s += c.pmf[static_cast<size_t>(i * kRes + j)];
    c.ring[static_cast<size_t>(i)] = s;
  }
  return c;
}

namespace {
// Picks an entry of probabilities p[0..n) (summing to `total`) for u in [0,1); u is rescaled into
// [0,1) within the entry. Entries of probability 0 are never picked.
int pick(const float* p, int n, float total, float& u) {
  float target = u * total, acc = 0;
  int last = -1;
  for (int k = 0; k < n; ++k) {
    if (!(p[k] > 0)) continue;
    last = k;
    if (target < acc + p[k] || k == n - 1) {
      u = std::clamp((target - acc) / p[k], 0.0f, 0x1.fffffep-1f);
      return k;
    }
    acc += p[k];
  }
  u = 0x1.fffffep-1f;  // rounding left target past the last nonzero entry
  return last;
}
}  // namespace

bool GuideCell::sample(float u1, float u2, Vec3& wi_world, float& pdf) const {
  float total = 0;
  for (float r : ring) total += r;
  const int i = pick(ring.data(), kRes, total, u1);
  if (i < 0) return false;
  const int j = pick(pmf.data() + i * kRes, kRes, ring[static_cast<size_t>(i)], u2);
  if (j < 0) return false;
  const float s1 = (static_cast<float>(i) + u1) / kRes, s2 = (static_cast<float>(j) + u2) / kRes;
  const Vec3 local = sample_cosine_hemisphere(std::min(s1, 0x1.fffffep-1f), std::min(s2, 0x1.fffffep-1f));
  if (!(local.z > 0)) return false;
  const Frame frame(guide_axis_vector(axis));
  wi_world = normalize(frame.to_world(local));
  // The density of the bin drawn (pdf_w's, but not recomputed from wi_world: rounding there may
  // put a direction on a bin's edge into the neighbour).
  pdf = local.z * kInvPi * kBins * pmf[static_cast<size_t>(i * kRes + j)];
  return pdf > 0 && is_finite(wi_world);
}

float GuideCell::pdf_w(Vec3 wi_world) const {
  const Vec3 local = Frame(guide_axis_vector(axis)).to_local(wi_world);
  if (!(local.z > 0)) return 0.0f;
  // The inverse of sample_cosine_hemisphere: u1 = r^2 = 1 - z^2, u2 = phi / 2 pi.
  const float u1 = std::clamp(local.x * local.x + local.y * local.y, 0.0f, 1.0f);
  float phi = std::atan2(local.y, local.x);
  if (phi < 0) phi += 2.0f * kPi;
  const int i = std::min(kRes - 1, static_cast<int>(u1 * kRes));
  const int j = std::min(kRes - 1, static_cast<int>(phi * (0.5f * kInvPi) * kRes));
  return local.z * kInvPi * kBins * pmf[static_cast<size_t>(i * kRes + j)];
}

uint64_t GatherGuide::key_of(Vec3 position, int axis) const {
  const Vec3 g = (position - origin_) * inv_cell_;
  auto coord = [](float v) { return static_cast<uint64_t>(std::clamp(v, 0.0f, 1048575.0f)) & 0xfffffu; };
  return (coord(g.x) << 43) | (coord(g.y) << 23) | (coord(g.z) << 3) | static_cast<uint64_t>(axis);
}

namespace {
// Cell's bin weights from rays_per_cell learning rays (LEARNING in the header).
std::array<double, GuideCell::kBins> learn_cell(const World& world, const SolutionGather& solution,
                                                std::span<const SurfacePoint* const> points, int axis, int rays,
                                                Rng rng) {
  constexpr int kBins = GuideCell::kBins, kRes = GuideCell::kRes;
  const Frame frame(guide_axis_vector(axis));
  std::vector<Ray> batch;
  std::vector<int> bin_of;
  batch.reserve(static_cast<size_t>(rays));
  bin_of.reserve(static_cast<size_t>(rays));
  for (int k = 0; k < rays; ++k) {
    const int b = k % kBins;
    const float s1 = (static_cast<float>(b / kRes) + rng.uniform()) / kRes;
    const float s2 = (static_cast<float>(b % kRes) + rng.uniform()) / kRes;
    const SurfacePoint& x = *points[static_cast<size_t>(k) % points.size()];
    const Vec3 dir = normalize(frame.to_world(sample_cosine_hemisphere(s1, s2)));
    if (!(dot(dir, x.ng) > 0) || !is_finite(dir)) continue;  // below this point's side
    batch.push_back(spawn_ray(world, x, dir));
    bin_of.push_back(b);
  }
  std::vector<Hit> hits(batch.size());
  intersect_incoherent(world.caster(), batch, hits);
  std::array<double, kBins> sum{}, count{};
  double all = 0, all_count = 0;
  for (size_t r = 0; r < batch.size(); ++r) {
    double v = 0;
    if (hits[r].valid()) v = luminance(solution.value(surface_hit_indirect(hits[r])));
    sum[static_cast<size_t>(bin_of[r])] += v;
    count[static_cast<size_t>(bin_of[r])] += 1;
    all += v;
    all_count += 1;
  }
  const double mean = all_count > 0 ? all / all_count : 0.0;
  std::array<double, kBins> w{};
  for (int b = 0; b < kBins; ++b)
    w[static_cast<size_t>(b)] =
        count[static_cast<size_t>(b)] > 0 ? sum[static_cast<size_t>(b)] / count[static_cast<size_t>(b)] : mean;
  return w;
}
}  // namespace

GatherGuide::GatherGuide(const World& world, const SolutionGather& solution, std::span<const SurfacePoint> points,
                         const GatherGuideOptions& options, uint64_t seed)
    : fraction_(options.fraction) {
  const auto t0 = SteadyClock::now();
  std::vector<const SurfacePoint*> diffuse;
  Vec3 lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
  for (const SurfacePoint& x : points) {
    if (!world.material(x.patch).is_exactly_diffuse()) continue;
    diffuse.push_back(&x);
    lo = min(lo, x.position);
    hi = max(hi, x.position);
  }
  stats_.points = diffuse.size();
  if (diffuse.empty() || !(fraction_ > 0)) return;
  const Vec3 extent = hi - lo;
  const float size = std::max({extent.x, extent.y, extent.z, 1e-6f}) / static_cast<float>(options.grid);
  origin_ = lo;
  inv_cell_ = 1.0f / size;
  // Points grouped by cell, cells in key order (deterministic whatever the points' order within).
  std::vector<std::pair<uint64_t, const SurfacePoint*>> keyed;
  keyed.reserve(diffuse.size());
  for (const SurfacePoint* x : diffuse) keyed.emplace_back(key_of(x->position, guide_axis_of(x->ng)), x);
  std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<size_t> begin;
  for (size_t i = 0; i < keyed.size(); ++i)
    if (i == 0 || keyed[i].first != keyed[i - 1].first) begin.push_back(i);
  begin.push_back(keyed.size());
  const size_t n = begin.size() - 1;
  cells_.resize(n);
  std::vector<const SurfacePoint*> flat(keyed.size());
  for (size_t i = 0; i < keyed.size(); ++i) flat[i] = keyed[i].second;
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(size_t{0}, n, [&](size_t c) {
      const int axis = static_cast<int>(keyed[begin[c]].first & 7u);
      const std::span<const SurfacePoint* const> pts(flat.data() + begin[c], begin[c + 1] - begin[c]);
      cells_[c] = GuideCell::from_weights(
          axis, learn_cell(world, solution, pts, axis, options.rays_per_cell, Rng(seed, static_cast<uint64_t>(c))));
    });
  });
  for (size_t c = 0; c < n; ++c) index_.emplace(keyed[begin[c]].first, static_cast<uint32_t>(c));
  stats_.cells = n;
  stats_.rays = static_cast<long long>(n) * options.rays_per_cell;
  stats_.seconds = seconds_since(t0);
}

const GuideCell* GatherGuide::find(const World& world, const SurfacePoint& x) const {
  if (cells_.empty() || !world.material(x.patch).is_exactly_diffuse()) return nullptr;
  const auto it = index_.find(key_of(x.position, guide_axis_of(x.ng)));
  return it == index_.end() ? nullptr : &cells_[it->second];
}

std::vector<SurfacePoint> guide_points(const World& world, const CameraRays& camera, int width, int height) {
  const double pixels = static_cast<double>(width) * height;
  const int stride = std::max(1, static_cast<int>(std::ceil(std::sqrt(pixels / GatherGuide::kMaxPoints))));
  std::vector<CameraSample> samples;
  for (int y = stride / 2; y < height; y += stride)
    for (int x = stride / 2; x < width; x += stride)
      samples.push_back(CameraSample{static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f, {}});
  PrimaryWave wave;
  wave.cast(world, camera, samples);
  std::vector<SurfacePoint> points;
  points.reserve(samples.size());
  for (const Hit& hit : wave.hits)
    if (hit.valid()) points.push_back(make_surface_point(world, hit));
  return points;
}

}  // namespace metrolux
