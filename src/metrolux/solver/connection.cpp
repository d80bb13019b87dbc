// Receiver-driven proposals (docs/DESIGN.md §6.5; see connection.h).
#include "metrolux/solver/connection.h"

#include "metrolux/solver/thin_sheets.h"

#include "metrolux/math/frame.h"
#include "metrolux/math/sampling.h"
#include "metrolux/util/check.h"
#include "metrolux/util/touch.h"

#include <algorithm>
#include <cmath>
#include <span>

namespace metrolux {

namespace {
constexpr double kAlbedoShare = 1.0 / 3.0;  // the albedo term's share of the receiver weights
constexpr double kMinComplement = 0.05;     // the least factor of the complement (connection.h)

// The point of U with source numbers (u1, u2) whose direction is the cosine branch's sample of
// `local` (the direction in the source side's frame, local.z > 0): the inverse of
// sample_cosine_hemisphere(u3', u4), which has r² = u3', φ = 2π u4, with u3 placed after the
// lobe's share pg (BasicMethod::map: u3 < pg chooses the lobe).
UnitPoint with_cosine_direction(double u1, double u2, const Vec3& local, double pg) {
  const double u3r = std::clamp(static_cast<double>(local.x * local.x + local.y * local.y), 0.0, 0.99999994);
  double u4 = std::atan2(static_cast<double>(local.y), static_cast<double>(local.x)) / (2 * kPi);
  if (u4 < 0) u4 += 1;
  return {u1, u2, std::min(pg + (1 - pg) * u3r, std::nextafter(1.0, 0.0)), u4 < 1 ? u4 : 0.0};
}
}  // namespace

ReceiverConnection::ReceiverConnection(const World& world, const RadianceState& state, const BasicMethod& basic,
                                       double area_floor_quantile, double uniform_share)
    : world_(world), state_(state), basic_(basic), area_(world.patch_count()), uniform_share_(uniform_share) {
  for (size_t p = 0; p < area_.size(); ++p) area_[p] = world.patch(p).area;
  for (const Material& m : world.scene().materials) material_albedo_.push_back(luminance(m.kd + m.ks));
  if (area_floor_quantile > 0 && !area_.empty()) {
    std::vector<float> sorted = area_;
    const size_t k =
        std::min(sorted.size() - 1, static_cast<size_t>(area_floor_quantile * static_cast<double>(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
    floor_area_ = sorted[k];
  }
  rebuild();
}

double ReceiverConnection::Complement::operator()(size_t s) const {
  return alpha > 0 ? std::max(kMinComplement, 1.0 - alpha * area[s / 2]) : 1.0;
}

ReceiverConnection::ReceiverDistribution::Columns ReceiverConnection::receiver_columns(size_t s) const {
  // A side's albedo weight; 0 for a side that reflects nothing (never a receiver) or is buried.
  if (!(world_.open_area_of(s) > 0)) return {0, 0, 0};
  const double f = area_factor(static_cast<uint32_t>(s));
  const double a = f * material_albedo_[world_.material_id(RadianceState::patch_of(s))];
  if (!(a > 0) || !std::isfinite(a)) return {0, 0, 0};
  const std::array<double, 2> l = state_.luminance_sums(s);
  const auto column = [](double x) { return std::isfinite(x) && x > 0 ? static_cast<float>(x) : 0.0f; };
  return {column(a), column(f * l[0]), column(f * l[1])};
}

void ReceiverConnection::add_to_totals(size_t s, const ReceiverDistribution::Columns& c, double sign) {
  const double area = area_[s / 2];
  totals_[0] += sign * c[1];
  totals_[1] += sign * c[2];
  totals_[2] += sign * area * c[1];
  totals_[3] += sign * area * c[2];
  albedo_sum_ += sign * c[0];
}

void ReceiverConnection::rebuild() {
  // The log names what changed since the last build if the state is at most one epoch on.
  const RadianceState& state = state_;
  const bool from_log = built_ && (state.epoch() == epoch_ || state.epoch() == epoch_ + 1);
  const size_t changed = !from_log ? state.side_count() : state.epoch() == epoch_ ? 0 : state.changes().size();
  if (ReceiverDistribution::use_tree(state.side_count(), changed))
    rebuild_tree(from_log);
  else
    rebuild_flat();
  built_ = true;
  epoch_ = state.epoch();
}

void ReceiverConnection::rebuild_flat() {
  const World& world = world_;
  const RadianceState& state = state_;
  const size_t sides = state.side_count();
  // A side's albedo weight; 0 for a side that reflects nothing (never a receiver) or is buried.
  auto albedo = [&](size_t s) -> double {
    if (!(world.open_area_of(s) > 0)) return 0.0;
    const double a =
        area_factor(static_cast<uint32_t>(s)) * material_albedo_[world.material_id(RadianceState::patch_of(s))];
    return a > 0 && std::isfinite(a) ? a : 0.0;
  };
  // The weights are written straight into the distribution's storage (no per-side temporaries,
  // reused: this is rebuilt every Metropolis iteration), the albedo recomputed rather than stored.
  const std::span<double> weight = receivers_.begin_flat(sides);
  double radiance_sum = 0, albedo_sum = 0, area_radiance_sum = 0;
  for (size_t s = 0; s < sides; ++s) {
    weight[s] = 0.0;
    const double a = albedo(s);
    if (!(a > 0)) continue;
    const double r = area_factor(static_cast<uint32_t>(s)) * std::max(0.0f, luminance(state.side(s).Ld));
    weight[s] = std::isfinite(r) ? r : 0.0;
    radiance_sum += weight[s];
    area_radiance_sum += weight[s] * area_[s / 2];
    albedo_sum += a;
  }
  // The complement of the uniform steps (connection.h): s_u A_i / Ā, Ā = Σ A r / Σ r.
  const double su_over_area =
      uniform_share_ > 0 && area_radiance_sum > 0 ? uniform_share_ * radiance_sum / area_radiance_sum : 0.0;
  const Complement complement{area_.data(), su_over_area};
  if (!(albedo_sum > 0)) {
    receivers_.end_flat([](size_t, double) { return 0.0; });  // empty: can_sample() is false
    return;
  }
  // Weights: radiance + c albedo, the albedo term a third of the total (all of it before any
  // radiance has arrived), in the prefix sum's pass.
  const double c = radiance_sum > 0 ? kAlbedoShare / (1 - kAlbedoShare) * radiance_sum / albedo_sum : 1.0;
  receivers_.end_flat([&](size_t s, double r) { return complement(s) * (r + c * albedo(s)); });
}

void ReceiverConnection::rebuild_tree(bool from_log) {
  const RadianceState& state = state_;
  ReceiverDistribution::Tree& tree = receivers_.begin_tree();
  const bool incremental = from_log && !receivers_.tree_is_new();
  if (!incremental) {
    // Every side (the weights are written straight into the tree's columns, reused).
    tree.reset(state.side_count(), Complement{area_.data(), 0.0});
    totals_ = {};
    albedo_sum_ = 0;
    for (size_t s = 0; s < state.side_count(); ++s) {
      const auto c = receiver_columns(s);
      if (c[0] == 0) continue;
      tree.set_columns(s, c);
      add_to_totals(s, tree.columns(s), 1);  // as stored
    }
  } else if (state.epoch() == epoch_ + 1) {
    // From the log alone: a side's albedo column is static (0: it receives nothing), its area
    // factor from the area in the log.
    const auto column = [](double x) { return std::isfinite(x) && x > 0 ? static_cast<float>(x) : 0.0f; };
    for (const SideChange& ch : state.changes()) {
      const ReceiverDistribution::Columns old = tree.columns(ch.side);
      if (old[0] == 0) continue;
      const double f = floor_area_ > 0 ? std::min(1.0, ch.area / floor_area_) : 1.0;  // area_factor
      const ReceiverDistribution::Columns c = {old[0], column(f * ch.lum[0]), column(f * ch.lum[1])};
      add_to_totals(ch.side, old, -1);
      tree.update(ch.side, c);
      add_to_totals(ch.side, tree.columns(ch.side), 1);  // as stored
    }
  }
  const double b = state.factor_b(), inv = state.factor_inv_n();
  const double radiance_sum = std::max(0.0, (b * totals_[0] + totals_[1]) * inv);
  const double area_radiance_sum = std::max(0.0, (b * totals_[2] + totals_[3]) * inv);
  // The complement of the uniform steps (connection.h): s_u A_i / Ā, Ā = Σ A r / Σ r; frozen
  // until it moves by more than kRefreeze.
  const double alpha =
      uniform_share_ > 0 && area_radiance_sum > 0 ? uniform_share_ * radiance_sum / area_radiance_sum : 0.0;
  const double frozen = tree.multiplier().alpha;
  if (!incremental || (alpha > 0) != (frozen > 0) || std::abs(alpha - frozen) > kRefreeze * frozen)
    tree.set_multiplier(Complement{area_.data(), alpha});
  if (!(albedo_sum_ > 0)) {
    tree.set_coefficients(0, 0, 0);  // empty: can_sample() is false
    return;
  }
  // Weights: radiance + c albedo, the albedo term a third of the total (all of it before any
  // radiance has arrived).
  const double c = radiance_sum > 0 ? kAlbedoShare / (1 - kAlbedoShare) * radiance_sum / albedo_sum_ : 1.0;
  tree.set_coefficients(c, b * inv, inv);
}

double ReceiverConnection::bytes_per_patch() const {
  const size_t patches = world_.patch_count();
  if (patches == 0) return 0.0;
  return (2.0 * static_cast<double>(patches) * receivers_.bytes_per_item() +
          static_cast<double>(area_.capacity() * sizeof(float))) /
         static_cast<double>(patches);
}

double ReceiverConnection::connection_density(const Transfer& t) const { return receiver_driven_density(t, 1, 0); }

double ReceiverConnection::gathering_density(const Transfer& t) const { return receiver_driven_density(t, 0, 1); }

double ReceiverConnection::receiver_driven_density(const Transfer& t, double connection_share,
                                                   double gathering_share) const {
  if (!t.valid || !(t.pdf_w_cosine > 0) || receivers_.empty()) return 0.0;
  const double q_over_area = receivers_.pmf(t.side) / static_cast<double>(area_[t.side / 2]);
  double d = 0;
  if (connection_share > 0) {
    const double r = t.distance;
    d += connection_share * q_over_area * r * r / (t.pdf_w_cosine * t.cos_x);
  }
  if (gathering_share > 0) {
    const size_t src = t.source;
    const double P = basic_.source_distribution().pmf(src), pg = basic_.lobe_probability(src);
    d += gathering_share * q_over_area * area_[src / 2] / (P * (1 - pg));
  }
  return d;
}

void ReceiverConnection::prefetch_density(const Transfer& t) const {
  if (!t.valid || receivers_.empty()) return;
  receivers_.prefetch(t.side);
  __builtin_prefetch(&area_[t.side / 2]);
  __builtin_prefetch(&area_[t.source / 2]);
}

bool ReceiverConnection::shooting_point(size_t src, float b1, float b2, const Vec3& w, UnitPoint& u) const {
  const SourceDistribution& sources = basic_.source_distribution();
  const double P = sources.pmf(src);
  // A source without a cosine branch (the sky when portals are its only openings, docs/DESIGN.md
  // §2.9) has no point of U that shoots along w this way.
  if (!(P > 0) || !(basic_.lobe_probability(src) < 1)) return false;
  const Vec3 local = Frame(state_.side_normal(src)).to_local(w);
  if (!(local.z > 0)) return false;
  // The inverse of sample_uniform_triangle (b1 = √u1' (1 - u2), b2 = √u1' u2) and of the cosine
  // branch (sample_cosine_hemisphere(u3', u4): r² = u3', φ = 2π u4).
  const double su = static_cast<double>(b1) + b2;
  const double u1r = std::clamp(su * su, 0.0, std::nextafter(1.0, 0.0));
  const double u2 = su > 0 ? std::clamp(b2 / su, 0.0, std::nextafter(1.0, 0.0)) : 0.0;
  const double u1 = std::min(sources.cdf(src) + u1r * P, std::nextafter(sources.cdf(src + 1), 0.0));
  u = with_cosine_direction(u1, u2, local, basic_.lobe_probability(src));
  return true;
}

bool ReceiverConnection::receiver_point(uint32_t side, double xb1, double xb2, PatchGeometry& gx, Vec3& x) const {
  auto [xc1, xc2] = sample_uniform_triangle(static_cast<float>(xb1), static_cast<float>(xb2));
  if (!world_.open_area().open(side, xc1, xc2)) return false;
  gx = world_.patch(RadianceState::patch_of(side));
  x = gx.point(xc1, xc2);
  return true;
}

bool ReceiverConnection::gathering_ray(uint32_t side, const Vec3& x, double d1, double d2, Ray& ray) const {
  const Vec3 n_x = state_.side_normal(side);
  const Vec3 wg = Frame(n_x).to_world(
      sample_cosine_hemisphere(std::min(static_cast<float>(d1), 0.99999994f), static_cast<float>(d2)));
  if (!(dot(wg, n_x) > 0) || !is_finite(wg)) return false;
  // From x itself with its own triangle skipped, as the shooting ray leaves y (BasicMethod::
  // make_ray): the gathering ray finds y exactly when the shooting ray from y finds x (no triangle
  // but x's and y's crosses the segment), which q_g assumes. An origin pushed off the surface, or
  // a tnear, would pass over neighbours closer than the push (the creases of a statue of tiny
  // triangles) at one end but not the other (docs/DESIGN.md §6.5).
  ray = Ray{x, wg, surface_tnear(x)};
  ray.skip = static_cast<uint32_t>(RadianceState::patch_of(side));
  return true;
}

bool ReceiverConnection::connect(const Draw& d, const PatchGeometry& gx, const Vec3& x, size_t src, double u1r,
                                 UnitPoint& u) const {
  // The source and y exactly as BasicMethod::map does from (u1, u2) = (v1, v2); none through a
  // source without a cosine branch (shooting_point).
  if (!(basic_.lobe_probability(src) < 1)) return false;
  const double v1 = d.v[3], v2 = d.v[4];
  auto [b1, b2] = sample_uniform_triangle(static_cast<float>(u1r), static_cast<float>(v2));
  if (!world_.open_area().open(src, b1, b2)) return false;
  const Vec3 y = world_.patch(RadianceState::patch_of(src)).point(b1, b2);
  const Vec3 n_y = state_.side_normal(src);
  const Vec3 dxy = x - y;
  const float len = length(dxy);
  if (!(len > 0) || !std::isfinite(len)) return false;
  const Vec3 w = dxy / len;
  const Vec3 local = Frame(n_y).to_local(w);
  if (!(local.z > 0)) return false;
  // The ray must arrive on the chosen side (front: against the winding normal).
  const bool front = dot(w, gx.normal) < 0;
  if (side_index(RadianceState::patch_of(d.side), front) != d.side) return false;
  // The direction's numbers by the inverse of the cosine branch (with_cosine_direction).
  u = with_cosine_direction(v1, v2, local, basic_.lobe_probability(src));
  return true;
}

void ReceiverConnection::prefetch_side(size_t s) const {
  const size_t p = RadianceState::patch_of(s);
  __builtin_prefetch(&world_.mesh().triangles[p]);
  __builtin_prefetch(&world_.patch_normal(p));
  touch(world_.open_area().fraction(s));
}

void ReceiverConnection::sample_many(std::span<Draw> draws) const {
  DCHECK(draws.size() <= kBatch);
  for (Draw& d : draws) d.ok = false;
  const SourceDistribution& sources = basic_.source_distribution();
  if (receivers_.empty() || sources.empty()) return;
  const size_t n = draws.size();
  // 1. The receivers (and a connection's source) by their CDFs: independent searches, which
  // overlap; then their data prefetched.
  static_assert(kBatch <= SourceDistribution::kMany);
  std::array<uint32_t, kBatch> src{};
  std::array<double, kBatch> u1r{}, v{}, vr{};
  std::array<size_t, kBatch> found{}, connection{};
  // The walks down the two trees a level at a time together (WeightTree::sample_many).
  for (size_t i = 0; i < n; ++i) v[i] = draws[i].v[0];
  receivers_.sample_many(v.data(), n, found.data(), nullptr);
  size_t m = 0;
  for (size_t i = 0; i < n; ++i) {
    draws[i].side = static_cast<uint32_t>(found[i]);
    if (!draws[i].gathering) {
      connection[m] = i;
      v[m++] = draws[i].v[3];
    }
  }
  sources.sample_many(v.data(), m, found.data(), vr.data());
  for (size_t j = 0; j < m; ++j) {
    src[connection[j]] = static_cast<uint32_t>(found[j]);
    u1r[connection[j]] = vr[j];
  }
  for (size_t i = 0; i < n; ++i) {
    prefetch_side(draws[i].side);
    if (!draws[i].gathering) prefetch_side(src[i]);
  }
  // 2. The points x; a connection is complete there, a gathering step has its ray.
  std::array<Ray, kBatch> rays;
  std::array<uint8_t, kBatch> index{};
  m = 0;
  for (size_t i = 0; i < n; ++i) {
    Draw& d = draws[i];
    PatchGeometry gx;
    Vec3 x;
    if (!receiver_point(d.side, d.v[1], d.v[2], gx, x)) continue;
    if (!d.gathering) {
      d.ok = connect(d, gx, x, src[i], u1r[i], d.u);
    } else if (gathering_ray(d.side, x, d.v[3], d.v[4], rays[m])) {
      index[m++] = static_cast<uint8_t>(i);
    }
  }
  if (m == 0) return;
  // 3. The gathering rays, cast together; their sources prefetched, then their points of U.
  std::array<Hit, kBatch> hits;
  world_.caster().intersect_many(std::span<const Ray>(rays.data(), m), std::span<Hit>(hits.data(), m));
  for (size_t k = 0; k < m; ++k) {
    if (!hits[k].valid()) continue;
    if (passes_solver_rays(world_, hits[k].prim)) {  // the same straight line as map's (thin_sheets.h)
      Rgb T{1.0f};
      float distance = 0;
      through_thin_sheets(world_, rays[k], hits[k], T, distance);
      if (!hits[k].valid()) continue;
    }
    const size_t s = side_index(hits[k].prim, hits[k].front);
    prefetch_side(s);
    sources.prefetch(s);
  }
  for (size_t k = 0; k < m; ++k) {
    if (!hits[k].valid()) continue;
    Draw& d = draws[index[k]];
    d.ok = shooting_point(side_index(hits[k].prim, hits[k].front), hits[k].b1, hits[k].b2, -rays[k].dir, d.u);
  }
}

bool ReceiverConnection::sample_one(const Numbers& v, bool gathering, UnitPoint& u, uint32_t& side) const {
  Draw d{v, gathering};
  sample_many(std::span<Draw>(&d, 1));
  u = d.u;
  side = d.side;
  return d.ok;
}

}  // namespace metrolux
