#include "metrolux/solver/basic_method.h"

#include "metrolux/math/frame.h"
#include "metrolux/math/sampling.h"
#include "metrolux/solver/thin_sheets.h"
#include "metrolux/util/check.h"
#include "metrolux/util/touch.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>

namespace metrolux {

// Source densities (docs/DESIGN.md §4 step 3). Side s leaves L(w) cos = M cos + R ⊙ Δf(w_rep, w) cos with
// M = Le + Ld; since Δf = ks lobe − (rho − kd)/pi, this is
//     (M − R ⊙ ks g/pi) cos  +  R ⊙ ks lobe cos,      ks g = rho(w_rep) − kd,
// a cosine part of mass pi M − R ks g and a lobe part of mass R ks g (the difference term moves
// energy from the cosine part into the lobe and integrates to zero). Sampling the lobe with
// probability p_glossy = Lum(R ⊙ ks g) / (pi Lum(M)) and the cosine otherwise makes
// L(w) cos / p(w) nearly constant, so neither the shooting weights nor the Metropolis importance
// spike off the lobe. The side itself is chosen by its power pi A Lum(M) (the difference part
// carries none); p_glossy is capped at 0.9 so that the cosine keeps the whole hemisphere covered.
// At contacts, A is the side's open area and buried parts neither shoot nor receive
// (open_area.cpp); with nothing buried the mapping is the one of docs/DESIGN.md §4 unchanged.
BasicMethod::BasicMethod(const World& world, const RadianceState& state, size_t rays_per_iteration)
    : world_(world), state_(state), rays_per_iteration_(rays_per_iteration) {
  for (size_t s = 0; s < state.side_count(); ++s)
    if (!is_black(state.emitted(s))) emitting_sides_.push_back(static_cast<uint32_t>(s));
  rebuild();
}

BasicMethod::GlossySource BasicMethod::compute_glossy_source(size_t s, double main) const {
  GlossySource gs;
  const Brdfs& brdfs = world_.brdfs();
  const GlossySide& st = state_.glossy(s);
  const uint32_t mat = world_.material_id(RadianceState::patch_of(s));
  // glossy_weight is 0 in these two cases (its own first tests), and so is p_glossy.
  if (!brdfs.material(mat).is_glossy() || !st.rep.valid()) return gs;
  const float cos_rep = dot(st.rep.w_world, state_.side_normal(s));
  if (!(cos_rep > 0)) return gs;
  const Rgb R = gs.R = state_.glossy_weight(s, false);  // capped: the cosine part stays >= 0
  if (!(main > 0)) return gs;
  const double lobe_mass = luminance(R * (brdfs.rho(mat, cos_rep) - brdfs.material(mat).kd));
  if (lobe_mass > 0 && std::isfinite(lobe_mass)) gs.p_glossy = static_cast<float>(std::min(0.9, lobe_mass / main));
  return gs;
}

SourceDistribution::Columns BasicMethod::source_columns(size_t s) const {
  const double open = world_.open_area_of(s);
  const std::array<double, 2> l = state_.luminance_sums(s);
  const auto column = [](double x) { return std::isfinite(x) && x > 0 ? static_cast<float>(x) : 0.0f; };
  const double scaled = open * source_scale(s);
  return {column(scaled * luminance(state_.emitted(s))), column(scaled * l[0]), column(scaled * l[1])};
}

namespace {
// The side's power pi A_open Lum(M) (the buried part shoots nothing, open_area.h); 0 if not finite.
double side_power(double main_exitance, float open_area) {
  const double power = open_area * main_exitance;
  return std::isfinite(power) ? power : 0.0;
}
}  // namespace

void BasicMethod::rebuild_flat() {
  constexpr size_t kGrain = 4096;  // sides or slots per task
  const size_t sides = state_.side_count(), slots = state_.slot_count();
  const std::span<double> w = cdf_.begin_flat(sides);
  frozen_Ld_.resize(sides);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, sides, kGrain), [&](const tbb::blocked_range<size_t>& r) {
    std::fill(w.begin() + static_cast<std::ptrdiff_t>(r.begin()), w.begin() + static_cast<std::ptrdiff_t>(r.end()),
              0.0);
    std::fill(frozen_Ld_.begin() + static_cast<std::ptrdiff_t>(r.begin()),
              frozen_Ld_.begin() + static_cast<std::ptrdiff_t>(r.end()), Rgb{0});
  });
  // A side's power pi A_open Lum(Le + Ld) is non-zero only if it emits or has a slot (a side
  // without one has Ld = 0): the emitting sides first, then every slot (emitting ones again, the
  // same value), with what it needs of its side kept in the slot (SlotInfo). The sky's sides are
  // weighed by World::sky_source_scale (1 without portals, docs/DESIGN.md §2.9).
  for (uint32_t s : emitting_sides_)
    w[s] = side_power(main_exitance(state_.main_radiance(s)), world_.open_area_of(s)) * source_scale(s);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, slots, kGrain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k != r.end(); ++k) {
      const SlotInfo& info = state_.slot_info(k);
      const Rgb Ld = frozen_Ld_[info.side] = state_.slot_value(k).Ld;
      w[info.side] = side_power(main_exitance(info.emits ? state_.emitted(info.side) + Ld : Ld), info.open_area);
      if (info.emits) w[info.side] *= source_scale(info.side);
    }
  });
  cdf_.end_flat();
}

void BasicMethod::rebuild_tree(bool from_log) {
  std::vector<Rgb>().swap(frozen_Ld_);  // read from the sums instead
  SourceDistribution::Tree& tree = cdf_.begin_tree();
  if (cdf_.tree_is_new() || !from_log) {
    tree.reset(state_.side_count());
    // A side's power is non-zero only if it emits or has a slot (a side without one has Ld = 0).
    for (uint32_t s : emitting_sides_) tree.set_columns(s, source_columns(s));
    for (size_t k = 0; k < state_.slot_count(); ++k) {
      const size_t s = state_.side_of_slot(k);
      tree.set_columns(s, source_columns(s));
    }
    tree.rebuild();
  } else if (state_.epoch() == epoch_ + 1) {
    // From the log alone (its lum and areas), not the sides' slots and the world's tables.
    const auto column = [](double x) { return std::isfinite(x) && x > 0 ? static_cast<float>(x) : 0.0f; };
    for (const SideChange& c : state_.changes()) {
      const float emission = c.emits ? tree.columns(c.side)[0] : 0.0f;  // static: as built
      const double scaled = c.open_area * source_scale(c.side);
      tree.update(c.side, {emission, column(scaled * c.lum[0]), column(scaled * c.lum[1])});
    }
  }
  tree.set_coefficients(1.0, state_.factor_b() * state_.factor_inv_n(), state_.factor_inv_n());
}

void BasicMethod::rebuild() {
  // The log names what changed since the last build if the state is at most one epoch on.
  const bool from_log = built_ && (state_.epoch() == epoch_ || state_.epoch() == epoch_ + 1);
  const size_t changed = !from_log ? state_.side_count() : state_.epoch() == epoch_ ? 0 : state_.changes().size();
  if (SourceDistribution::use_tree(state_.side_count(), changed))
    rebuild_tree(from_log);
  else
    rebuild_flat();
  built_ = true;
  epoch_ = state_.epoch();
  // The probability that a source is a sky side (the portal shots' share, docs/DESIGN.md §2.9).
  sky_pmf_ = 0;
  if (world_.portal_share() > 0 && !cdf_.empty())
    for (uint32_t s : emitting_sides_)
      if (world_.is_sky(RadianceState::patch_of(s))) sky_pmf_ += cdf_.pmf(s);
  // The glossy sources are frozen only while there are no more glossy slots than rays to read
  // them; a side's lobe probability is non-zero only if it emits or has a slot.
  const bool freeze = state_.glossy_side_count() > 0 && state_.glossy_slot_count() <= rays_per_iteration_;
  if (!freeze) {
    std::vector<GlossySource>().swap(glossy_sources_);
    return;
  }
  if (glossy_sources_.size() != state_.glossy_side_count())
    glossy_sources_.assign(state_.glossy_side_count(), GlossySource{});
  const auto compute = [&](size_t s) {
    glossy_sources_[state_.glossy_index(s)] = compute_glossy_source(s, main_exitance(state_.main_radiance(s)));
  };
  for (uint32_t s : emitting_sides_)
    if (state_.has_glossy(s)) compute(s);
  const std::vector<uint32_t>& glossy = state_.glossy_slot_sides();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, glossy.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t j = r.begin(); j != r.end(); ++j) compute(glossy[j]);
  });
}

BasicMethod BasicMethod::remembered(std::span<const UnitPoint> points) const {
  BasicMethod m(world_, state_, Remembering{});
  for (const UnitPoint& u : points) {
    if (cdf_.empty()) break;
    RememberedSource r;
    r.u1 = u[0];
    const size_t src = cdf_.sample(u[0]);
    r.side = static_cast<uint32_t>(src);
    r.cdf = cdf_.cdf(src);
    r.pmf = cdf_.pmf(src);
    r.p_glossy = p_glossy(src);
    m.remembered_.push_back(r);
  }
  return m;
}

bool BasicMethod::source_of(double u1, size_t& src, double& u1r, float& pg) const {
  if (!cdf_.empty()) {
    src = cdf_.sample(u1, &u1r);
    pg = p_glossy(src);
    return true;
  }
  for (const RememberedSource& r : remembered_) {
    if (r.u1 != u1) continue;
    src = r.side;
    u1r = std::clamp((u1 - r.cdf) / r.pmf, 0.0, std::nextafter(1.0, 0.0));  // as the distribution's sample
    pg = r.p_glossy;
    return true;
  }
  return false;
}

double BasicMethod::bytes_per_patch() const {
  const double patches = static_cast<double>(std::max<size_t>(1, world_.patch_count()));
  return 2.0 * cdf_.bytes_per_item() +
         static_cast<double>(glossy_sources_.capacity() * sizeof(GlossySource) + frozen_Ld_.capacity() * sizeof(Rgb) +
                             emitting_sides_.capacity() * sizeof(uint32_t)) /
             patches;
}

UnitPoint BasicMethod::carry_over(const UnitPoint& u, const BasicMethod& previous) const {
  if (cdf_.empty()) return u;
  size_t src = 0;
  double u1r = 0;
  float pg_old_f = 0;
  if (!previous.source_of(u[0], src, u1r, pg_old_f)) return u;
  if (!(cdf_.pmf(src) > 0)) return u;
  UnitPoint v = u;
  v[0] = std::min(cdf_.cdf(src) + u1r * cdf_.pmf(src), std::nextafter(cdf_.cdf(src + 1), 0.0));
  const double pg_old = pg_old_f, pg_new = p_glossy(src);
  const bool glossy = u[2] < pg_old;
  const double r = glossy ? u[2] / pg_old : (u[2] - pg_old) / (1.0 - pg_old);
  v[2] = glossy && pg_new > 0 ? r * pg_new : pg_new + r * (1.0 - pg_new);
  v[2] = std::clamp(v[2], 0.0, std::nextafter(1.0, 0.0));
  return v;
}

namespace {
// finish() of a hit that may lie on a thin sheet: the transfer to what the line meets behind
// the sheets, scaled by their transmittance (solver/thin_sheets.h).
Transfer finish_through_sheets(const BasicMethod& basic, const World& world, const TransferRay& r, Hit hit) {
  if (!passes_solver_rays(world, hit.prim)) return basic.finish(r, hit);
  Rgb T{1.0f};
  float distance = 0;
  if (!through_thin_sheets(world, r.ray, hit, T, distance)) return Transfer{};
  Transfer t = basic.finish(r, hit);
  if (!t.valid) return t;
  t.E = t.E * T;
  t.E_ind = t.E_ind * T;
  t.importance = std::abs(luminance(t.E * t.rho)) * kInvPi;
  t.distance = distance;
  if (!(t.importance > 0) || !std::isfinite(t.importance)) return Transfer{};
  return t;
}

// The geometry and densities of a source ray from y (on patch src_patch, side src) along w, as
// every branch of make_ray_from sets them; its radiance is the caller's.
void set_source_ray(TransferRay& r, Vec3 y, Vec3 w, size_t src_patch, size_t src, float cos_y, float pdf_w,
                    float pdf_w_cosine, double density_a) {
  r.ray = Ray{y, w, surface_tnear(y)};
  r.ray.skip = static_cast<uint32_t>(src_patch);
  r.source = static_cast<uint32_t>(src);
  r.cos_y = cos_y;
  r.pdf_w = pdf_w;
  r.pdf_w_cosine = pdf_w_cosine;
  r.density_a = density_a;
}
}  // namespace

Transfer BasicMethod::map(const UnitPoint& u) const {
  TransferRay r;
  Hit hit;
  if (!make_ray(u, r) || !world_.caster().intersect(r.ray, hit)) return Transfer{};
  return finish_through_sheets(*this, world_, r, hit);
}

bool BasicMethod::make_ray(const UnitPoint& u, TransferRay& r) const {
  if (cdf_.empty()) return false;
  double u1r = 0;
  const size_t src = cdf_.sample(u[0], &u1r);
  return make_ray_from(src, u1r, u, r);
}

bool BasicMethod::make_ray_from(size_t src, double u1r, const UnitPoint& u, TransferRay& r) const {
  // u1 -> source side by power, u1 rescaled + u2 -> uniform point (paper §2.1).
  const double P_src = cdf_.pmf(src);
  const size_t src_patch = RadianceState::patch_of(src);
  const PatchGeometry& gy = world_.patch(src_patch);
  auto [b1, b2] = sample_uniform_triangle(static_cast<float>(u1r), static_cast<float>(u[1]));
  // y stays uniform on the triangle; from a buried part it carries nothing (open_area.cpp).
  if (!world_.open_area().open(src, b1, b2)) return false;
  const Vec3 y = gy.point(b1, b2);
  const Vec3 n_y = state_.side_normal(src);
  if (world_.is_sky(src_patch)) return make_sky_ray(src, src_patch, u1r, y, n_y, P_src / gy.area, u, r);

  // u3 chooses the diffuse or the glossy part; rescaled u3 and u4 sample the direction.
  const GlossySource gs = glossy_source(src);
  Vec3 w_rep{};
  if (!is_black(gs.R)) w_rep = state_.glossy(src).rep.w_world;  // p_glossy > 0 only if so
  const float pg = gs.p_glossy;
  const bool glossy = u[2] < pg;
  const float u3 = static_cast<float>(glossy ? u[2] / pg : (u[2] - pg) / (1.0 - pg));
  const float u4 = static_cast<float>(u[3]);
  const uint32_t mat = world_.material_id(src_patch);
  const float exponent = world_.brdfs().material(mat).exponent;
  const Vec3 axis = pg > 0 ? reflect(w_rep, n_y) : Vec3{};
  const Frame frame(n_y);
  Vec3 w = glossy ? sample_phong_lobe(exponent, axis, u3, u4)
                  : frame.to_world(sample_cosine_hemisphere(std::min(u3, 0.99999994f), u4));
  const float cos_y = dot(w, n_y);
  if (!(cos_y > 0) || !is_finite(w)) return false;
  const float pdf_w = (1.0f - pg) * cos_y * kInvPi + (pg > 0 ? pg * phong_lobe_pdf_w(exponent, axis, w) : 0.0f);
  if (!(pdf_w > 0)) return false;

  // From y itself, its own triangle skipped (not pushed off it): the visibility of x from y is
  // then exactly that of y from x by a gathering ray (connection.cpp; docs/DESIGN.md §6.5).
  set_source_ray(r, y, w, src_patch, src, cos_y, pdf_w, glossy ? 0.0f : (1.0f - pg) * cos_y * kInvPi, P_src / gy.area);
  // Source radiance toward w, split by linearity into emitted and reflected parts (§5).
  // The lamps' light the side reflects (World::point_direct, docs/DESIGN.md §2.7) is reflected
  // light: it goes with L_refl (0 without point lights: the same bits as before).
  r.L_emit = world_.own_emission(src_patch, RadianceState::is_front(src));
  // >= 0: so is every deposit. R frozen at rebuild or computed now from the frozen state:
  // reflected_radiance(src, w, false) bit for bit.
  r.L_refl = state_.reflected_radiance_with(source_Ld(src), gs.R, mat, frame, w_rep, w);
  if (!world_.point_lights().empty()) r.L_refl += world_.point_direct(src);
  return true;
}

// A ray from the sky enclosure (docs/DESIGN.md §2.6, §2.9). With portals, u3 < p_portal
// (World::portal_share) makes it a portal shot (make_portal_ray); otherwise, u3 rescaled, u3 <
// p_env (0 for a uniform sky) takes the direction from the environment's own distribution (w =
// -d, d ~ Environment::sample), else the cosine about the inward normal, as every diffuse source.
// The density is the mixture's, (1 - p_env) cos/pi + p_env pdf_env(-w) (times 1 - p_portal, plus
// the portal shots' density of the same line, sky_line_density), so that all branches are one
// estimator; the cosine branch is what connections and gathering steps invert (pdf_w_cosine,
// lobe_probability). The ray carries the environment's radiance seen along -w.
bool BasicMethod::make_sky_ray(size_t src, size_t src_patch, double u1r, Vec3 y, Vec3 n_y, double density_a,
                               const UnitPoint& u, TransferRay& r) const {
  const Environment& env = *world_.environment();
  const float pp = world_.portal_share();
  if (pp > 0 && u[2] < pp) return make_portal_ray(src, u1r, u, r);
  const float pe = world_.sky_shoot_environment_probability();
  const double u3o = pp > 0 ? (u[2] - pp) / (1.0 - pp) : u[2];
  const bool from_env = u3o < pe;
  const float u3 = static_cast<float>(from_env ? u3o / pe : (u3o - pe) / (1.0 - pe));
  const float u4 = static_cast<float>(u[3]);
  Vec3 w;
  if (from_env) {
    float pdf = 0;
    w = -env.sample(u3, u4, pdf);
    if (!(pdf > 0)) return false;
  } else {
    w = Frame(n_y).to_world(sample_cosine_hemisphere(std::min(u3, 0.99999994f), u4));
  }
  const float cos_y = dot(w, n_y);
  if (!(cos_y > 0) || !is_finite(w)) return false;
  float pdf_w = (1.0f - pe) * cos_y * kInvPi + (pe > 0 ? pe * env.pdf(-w) : 0.0f);
  if (pp > 0) pdf_w = static_cast<float>(sky_line_density(y, w, cos_y, density_a, pdf_w, SIZE_MAX) / density_a);
  if (!(pdf_w > 0)) return false;
  const float pdf_cos = from_env ? 0.0f : (1.0f - pp) * (1.0f - pe) * cos_y * kInvPi;
  set_source_ray(r, y, w, src_patch, src, cos_y, pdf_w, pdf_cos, density_a);
  r.L_emit = env.radiance(-w);
  r.L_refl = Rgb{0.0f};
  return true;
}

// The density per unit area at y and unit solid angle of every sky shot along the line y + t w
// (docs/DESIGN.md §2.9): the enclosure's own, (1 - p_portal) density_a pdf_w_own (pdf_w_own: its
// env/cosine mixture at y), plus the portal shots', P_sky p_portal SkyPortals::density (P_sky: the
// probability that u1 chooses a sky side, each of which makes a portal shot with p_portal).
double BasicMethod::sky_line_density(Vec3 y, Vec3 w, float cos_y, double density_a, float pdf_w_own,
                                     size_t portal) const {
  const float pp = world_.portal_share();
  const float pe = world_.sky_shoot_environment_probability();
  const double own = pp < 1 ? (1.0 - pp) * density_a * pdf_w_own : 0.0;
  return own + sky_pmf_ * pp * world_.portals().density(y, w, cos_y, pe, *world_.environment(), portal);
}

// A portal shot (docs/DESIGN.md §2.9): u1 (rescaled within the sky side it chose) picks a portal
// by area and, with u2, a uniform point p on it; u3 (rescaled) and u4 a direction w entering
// through it (SkyPortals::sample_direction). The line is traced back from p to the enclosure
// (y on face j'), and the ray leaves y along w as any sky ray, so that whatever lies between the
// enclosure and the portal is met; its density is sky_line_density of the line. The transfer's
// source stays the side u1 chose (its CDF interval is where local steps keep u1).
bool BasicMethod::make_portal_ray(size_t src, double u1r, const UnitPoint& u, TransferRay& r) const {
  const Environment& env = *world_.environment();
  const SkyPortals& portals = world_.portals();
  const float pp = world_.portal_share(), pe = world_.sky_shoot_environment_probability();
  double a = 0;
  const size_t k = portals.pick(u1r, a);
  const SkyPortals::PortalFrame& f = portals.portal(k);
  const Vec3 p = f.corner + f.e1 * static_cast<float>(a) + f.e2 * static_cast<float>(u[1]);
  Vec3 w;
  if (!portals.sample_direction(k, static_cast<float>(u[2] / pp), static_cast<float>(u[3]), pe, env, w)) return false;
  Vec3 y;
  const SkyPortals::Face* face = portals.enclosure_exit(p, -w, y);
  if (!face) return false;
  const size_t patch = face->patch, side = face->side;
  const float cos_y = dot(w, state_.side_normal(side));
  if (!(cos_y > 0)) return false;
  const double density_a = cdf_.pmf(side) / world_.patch_area(patch);
  if (!(density_a > 0)) return false;
  const float pdf_own = (1.0f - pe) * cos_y * kInvPi + (pe > 0 ? pe * env.pdf(-w) : 0.0f);
  const float pdf_w = static_cast<float>(sky_line_density(y, w, cos_y, density_a, pdf_own, k) / density_a);
  if (!(pdf_w > 0) || !std::isfinite(pdf_w)) return false;
  set_source_ray(r, y, w, patch, side, cos_y, pdf_w, 0.0f, density_a);
  r.source = static_cast<uint32_t>(src);
  r.L_emit = env.radiance(-w);
  r.L_refl = Rgb{0.0f};
  return true;
}

// The receiving patch's directional albedo kd + ks g(cos_x), its kd tinted by the texture's
// mean over the patch (world/surface_texture.h): the patch reflects its own part of the texture.
Rgb BasicMethod::receiver_rho(uint32_t mat, uint32_t patch, float cos_x) const {
  const Rgb rho = world_.brdfs().rho(mat, cos_x);
  if (!world_.textures().textured()) return rho;
  const Rgb kd = world_.brdfs().material(mat).kd;
  return rho + kd * (world_.textures().patch_tint(patch).kd - Rgb{1.0f});
}

Transfer BasicMethod::finish(const TransferRay& r, const Hit& hit) const {
  Transfer t;
  const size_t recv = side_index(hit.prim, hit.front);
  // The receiver's radiance is the mean over its open part: hits elsewhere are dropped and the
  // estimate is normalised by the open area (open_area.cpp).
  const float area_x = world_.open_area_of(recv);
  if (!(area_x > 0) || !world_.open_area().open(recv, hit.b1, hit.b2)) return t;
  const Vec3 w = r.ray.dir;
  const float cos_x = std::abs(dot(w, world_.patch_normal(hit.prim)));
  if (!(cos_x > 0)) return t;
  const uint32_t recv_mat = world_.material_id(hit.prim);
  const Rgb rho = receiver_rho(recv_mat, hit.prim, cos_x);
  if (is_black(rho)) return t;

  const double K = r.cos_y / (area_x * r.density_a * r.pdf_w);
  t.E = (r.L_emit + r.L_refl) * static_cast<float>(K);
  t.E_ind = r.L_refl * static_cast<float>(K);
  t.importance = std::abs(luminance(t.E * rho)) * kInvPi;
  if (!(t.importance > 0) || !std::isfinite(t.importance) || !is_finite(t.E)) return t;
  t.valid = true;
  t.side = static_cast<uint32_t>(recv);
  t.source = r.source;
  t.wi_world = -w;
  t.cos_x = cos_x;
  t.distance = hit.t;
  t.pdf_w_cosine = r.pdf_w_cosine;
  t.rho = rho;
  t.glossy_receiver = world_.brdfs().material(recv_mat).is_glossy();
  return t;
}

// What make_ray_from reads of side src besides the CDF: the patch's triangle, frame, open
// fraction and material id, the side's slot index and its frozen glossy source, or without those
// the side's glossy state it is computed from (the vertices need the triangle first and the
// side's sums its slot index: map_batch prefetches them next).
void BasicMethod::prefetch_source(size_t src) const {
  const size_t p = RadianceState::patch_of(src);
  __builtin_prefetch(&world_.mesh().triangles[p]);
  __builtin_prefetch(&world_.patch_normal(p));
  __builtin_prefetch(&world_.mesh().material_ids[p]);
  if (!frozen_Ld_.empty())
    __builtin_prefetch(&frozen_Ld_[src]);
  else
    state_.prefetch_slot_index(src);  // (its sums: map_batch's next phase, once the index is in)
  if (state_.has_glossy(src)) {
    const size_t g = state_.glossy_index(src);
    if (!glossy_sources_.empty())
      __builtin_prefetch(&glossy_sources_[g]);
    else
      __builtin_prefetch(&state_.glossy_by_index(g));
  }
  touch(world_.open_area().fraction(src));
}

// What finish reads of the hit's patch: its frame (normal, area), open fraction and material id.
void BasicMethod::prefetch_receiver(const Hit& hit) const {
  __builtin_prefetch(&world_.patch_normal(hit.prim));
  __builtin_prefetch(&world_.mesh().material_ids[hit.prim]);
  touch(world_.open_area().fraction(side_index(hit.prim, hit.front)));
}

void BasicMethod::map_batch(std::span<const UnitPoint> u, std::span<Transfer> out) const {
  static_assert(kBatch <= 256, "ray indices are bytes");
  DCHECK(u.size() <= kBatch && out.size() == u.size());
  const size_t n = u.size();
  for (Transfer& t : out) t = Transfer{};
  if (cdf_.empty()) return;
  // 1. The source sides (independent searches of the CDF overlap), their data prefetched.
  static_assert(kBatch <= SourceDistribution::kMany);
  std::array<uint32_t, kBatch> src;
  std::array<double, kBatch> u1, u1r;
  std::array<size_t, kBatch> found;
  for (size_t i = 0; i < n; ++i) u1[i] = u[i][0];
  cdf_.sample_many(u1.data(), n, found.data(), u1r.data());  // the walks down the tree together
  for (size_t i = 0; i < n; ++i) {
    src[i] = static_cast<uint32_t>(found[i]);
    prefetch_source(src[i]);
  }
  // 2. The source triangles' vertices and representatives, now that the triangles and frozen
  // glossy parts are (mostly) in cache.
  const TriangleMesh& mesh = world_.mesh();
  for (size_t i = 0; i < n; ++i) {
    const auto& tri = mesh.triangles[RadianceState::patch_of(src[i])];
    for (uint32_t v : tri) __builtin_prefetch(&mesh.positions[v]);
    if (frozen_Ld_.empty()) state_.prefetch_side(src[i]);  // the sums Ld is read from
    // (Computed glossy sources had their state prefetched with the rest.)
    if (glossy_sources_.empty() || !state_.has_glossy(src[i])) continue;
    const size_t g = state_.glossy_index(src[i]);
    if (!is_black(glossy_sources_[g].R)) __builtin_prefetch(&state_.glossy_by_index(g));
  }
  // 3. The rays, compacted (index[k]: the point ray k belongs to).
  std::array<TransferRay, kBatch> rays;
  std::array<Ray, kBatch> cast;
  std::array<uint8_t, kBatch> index;
  size_t m = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!make_ray_from(src[i], u1r[i], u[i], rays[m])) continue;
    cast[m] = rays[m].ray;
    index[m++] = static_cast<uint8_t>(i);
  }
  // 4. Cast together.
  std::array<Hit, kBatch> hits;
  world_.caster().intersect_many(std::span<const Ray>(cast.data(), m), std::span<Hit>(hits.data(), m));
  // 5. The receivers' data prefetched, then the receiver halves.
  for (size_t k = 0; k < m; ++k)
    if (hits[k].valid()) prefetch_receiver(hits[k]);
  for (size_t k = 0; k < m; ++k)
    if (hits[k].valid()) out[index[k]] = finish_through_sheets(*this, world_, rays[k], hits[k]);
}

}  // namespace metrolux
