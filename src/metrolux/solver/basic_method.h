#pragma once
// The basic method of paper §2.1 / docs/DESIGN.md §4: a point u of the unit cube [0,1)^4 is
// mapped, with the radiance frozen for one iteration, to a source side j (u1, by power), a
// uniform point y on it (u1 rescaled, u2), a direction w (u3 chooses the diffuse or the glossy
// part of j's outgoing radiance, rescaled u3 and u4 sample it) and, by casting one ray, the
// receiving point x on side i. It returns the transfer's plain-shooting irradiance sample and
// the Metropolis importance I(u) (docs/DESIGN.md §5.1).
#include "metrolux/math/weight_distribution.h"
#include "metrolux/solver/radiance_state.h"
#include "metrolux/solver/unit_point.h"

#include <span>
#include <vector>

namespace metrolux {

struct Transfer {
  bool valid = false;            // false: no hit, a receiver that reflects nothing, or y or x in a
                                 // buried part of its side (I = 0)
  uint32_t side = 0;             // receiving side index
  uint32_t source = 0;           // source side index (the side u1 chose)
  float importance = 0;          // I(u) = |Lum(E ⊙ rho_i(wi))| / pi
  Rgb E{0};                      // E = L_j(w) cos(theta_y) / (A_i (P_j / A_j) p_w(w)) (A_i: open area), the
                                 // plain-shooting irradiance sample (docs/DESIGN.md §5.5)
  Rgb E_ind{0};                  // the part of E whose source radiance was reflected, not emitted
  Vec3 wi_world;                 // unit direction from x toward y
  float cos_x = 0;               // cosine at the receiver
  float distance = 0;            // |x - y| (for the densities of other mappings, connection.h)
  float pdf_w_cosine = 0;        // the cosine branch's share of p_w(w), (1 - p_glossy) cos(theta_y) / pi, if
                                 // u3 chose the cosine part; 0 if it chose the lobe (connection.h)
  Rgb rho{0};                    // the receiver's directional albedo rho_i(cos_x) (for its deposits)
  bool glossy_receiver = false;  // the receiver's material has a lobe
};

// The source half of a transfer (BasicMethod::make_ray): the ray from the source point y toward
// w, and what the receiver half (BasicMethod::finish) needs of the source, so that the ray can be
// cast between the two, alone or with others (BasicMethod::map_batch).
struct TransferRay {
  Ray ray;                   // from y (offset off the source side) toward the unit direction w
  uint32_t source = 0;       // source side index
  float cos_y = 0;           // cos(theta_y) > 0
  float pdf_w = 0;           // p_w(w) of both parts (cosine and lobe) > 0
  float pdf_w_cosine = 0;    // as Transfer::pdf_w_cosine
  double density_a = 0;      // P_j / A_j: the area density of y
  Rgb L_emit{0}, L_refl{0};  // L_j(w), split into its emitted and reflected parts (docs/DESIGN.md §5)
};

// The source sides by power (docs/DESIGN.md §4 step 1, §7.3): flat, the weights
// pi A_open Lum(Le + Ld) from the float Ld; or a tree with the columns A_open Lum(Le),
// A_open Lum(S_scaled), A_open Lum(S_absolute) and the coefficients 1, b/n, 1/n, so that
// w_s = A_open Lum(Le + Ld) (Ld read from the sums, up to its rounding to float).
using SourceDistribution = WeightDistribution<UnitMultiplier>;

class BasicMethod {
 public:
  // Freezes the radiance of `state` for one iteration: the distribution of the sides by power
  // pi A_open Lum(Le + Ld) (A_open: the side's open area, World::open_area_of), in patch
  // (Morton) order, and each glossy side's lobe probability (see the .cpp). `rays_per_iteration`
  // is about how many rays will be mapped before the next rebuild: the glossy sources' lobe
  // probability and R are frozen at each rebuild while the glossy sides with a slot are no more
  // than that, and computed per ray from the (frozen) state otherwise, with the same bits (work
  // per side and iteration pays only where a side sends about a ray per iteration, docs/DESIGN.md
  // §7.7).
  explicit BasicMethod(const World& world, const RadianceState& state, size_t rays_per_iteration = SIZE_MAX);

  // Freezes the radiance again from the state as it is now, reusing this mapping's storage. In
  // the flat form (SourceDistribution::use_tree false: few sides, or many of them changed) every
  // side's power is computed (O(sides)); in the tree form, if the state's change log is one epoch
  // on from the last (re)build, only the sides it changed are updated (O(changed + sides/64)) and
  // the new factors b, 1/n applied to all at once; otherwise (or the first tree build) every side
  // is (O(sides)). The frozen glossy sources of
  // the glossy sides with a slot are recomputed (their number is bounded by the rays, below).
  void rebuild();

  // What carry_over needs of this mapping to carry `points` over to a later one: a mapping that
  // cannot shoot but remembers, for each point, its source side, the side's CDF interval and its
  // lobe probability (a few bytes per point instead of a second CDF over every side).
  BasicMethod remembered(std::span<const UnitPoint> points) const;

  // Bytes of this mapping per patch (the source distribution, lobe probabilities, the emitting
  // sides), for stats.
  double bytes_per_patch() const;

  // One ray. Deterministic in u. The same as make_ray, casting the ray, then finish.
  Transfer map(const UnitPoint& u) const;

  // Up to kBatch points at once, out[i] = map(u[i]) bit for bit: the source halves of all, with
  // the source data of the later points prefetched while the earlier ones are computed, the rays
  // cast together (RayCaster::intersect_many), then the receiver halves with their data
  // prefetched the same way (independent rays overlap their cache misses).
  static constexpr size_t kBatch = 32;
  void map_batch(std::span<const UnitPoint> u, std::span<Transfer> out) const;

  // The source half of map: u1 -> source side by power, u1 rescaled and u2 -> a uniform point y
  // on it, u3 and u4 -> a direction w. False (r unspecified) if u gives no ray: no power, y in a
  // buried part of its side, or a direction below the side.
  bool make_ray(const UnitPoint& u, TransferRay& r) const;
  // The receiver half of map: the transfer of ray r (from make_ray) that hit `hit` (valid).
  Transfer finish(const TransferRay& r, const Hit& hit) const;
  // The receiving patch's directional albedo at cos_x, kd tinted by its texture mean.
  Rgb receiver_rho(uint32_t mat, uint32_t patch, float cos_x) const;

  // The point of this iteration's cube that gives the transfer `previous` gave for u (same
  // source side, point and, where the diffuse/glossy choice survives, direction): Metropolis
  // chains keep their state across the change of CDF at an iteration boundary, so they stay
  // close to the stationary density instead of restarting (docs/DESIGN.md §4, §6.3). `previous`
  // is the last iteration's mapping or what it remembered of u (remembered()). If the source
  // side no longer carries power (or `previous` knows nothing of u), u is returned as it is.
  UnitPoint carry_over(const UnitPoint& u, const BasicMethod& previous) const;

  bool can_shoot() const { return !cdf_.empty(); }
  // The source distribution (u1 -> side) and a side's lobe probability (u3 < p_glossy: the
  // lobe), for mappings built on this one (solver/connection.h) and patch-local small steps.
  const SourceDistribution& source_distribution() const { return cdf_; }
  float lobe_probability(size_t side) const { return p_glossy(side); }

 private:
  struct RememberedSource {
    double u1 = 0;            // the point's u1
    double cdf = 0, pmf = 0;  // its source's CDF interval
    uint32_t side = 0;
    float p_glossy = 0;
  };
  // The source of u1 with u1 rescaled to its interval and the source's lobe probability; false
  // if this mapping cannot tell (empty, or a remembered one that does not know u1).
  bool source_of(double u1, size_t& src, double& u1r, float& pg) const;
  struct Remembering {};
  BasicMethod(const World& world, const RadianceState& state, Remembering)
      : world_(world), state_(state), rays_per_iteration_(0) {}

  const World& world_;
  const RadianceState& state_;
  SourceDistribution cdf_;
  uint64_t epoch_ = 0;  // the state's change-log epoch cdf_ was last brought up to
  bool built_ = false;
  // Side s's columns in the tree form from the state as it is now.
  SourceDistribution::Columns source_columns(size_t s) const;
  // World::sky_source_scale for a side of the sky enclosure, 1 for every other side.
  float source_scale(size_t s) const {
    return world_.is_sky(RadianceState::patch_of(s)) ? world_.sky_source_scale() : 1.0f;
  }
  // The flat form from every side's power (the emitting sides and the slots), and frozen_Ld_,
  // O(sides).
  void rebuild_flat();
  // With the flat form, every side's Ld as read from the state at rebuild (12 bytes a side:
  // the flat form is for few sides), so that a ray reads its source's Ld with one load instead of
  // from the sums through the slot index (the same bits); empty with the tree form.
  std::vector<Rgb> frozen_Ld_;
  Rgb source_Ld(size_t s) const { return !frozen_Ld_.empty() ? frozen_Ld_[s] : state_.side(s).Ld; }
  // The tree form: every side (the first tree build, or !from_log), or the sides the log names;
  // then the factors as coefficients.
  void rebuild_tree(bool from_log);
  // What make_ray needs of a glossy side's lobe besides w_rep; all zero for a diffuse side.
  struct GlossySource {
    float p_glossy = 0;  // probability of sampling the lobe around the mirrored w_rep
    Rgb R{0};            // RadianceState::glossy_weight(s, false) (capped); black: no difference term
  };
  // Side s's GlossySource from the state as it is now, given its main exitance pi Lum(Le + Ld).
  GlossySource compute_glossy_source(size_t s, double main_exitance) const;
  // The frozen GlossySources (the state changes only between iterations, at the update that
  // precedes rebuild), per glossy side by RadianceState::glossy_index, while the glossy slots are
  // no more than rays_per_iteration_ (else empty, and make_ray computes them). Computed by
  // rebuild for the sides it gives a power (the emitting ones and those with a slot). Slots are
  // never taken away, so the sides rebuild computes only ever grow in number and the others keep
  // the all-zero entry they were allocated with: no pass over every glossy side.
  std::vector<GlossySource> glossy_sources_;
  size_t rays_per_iteration_;
  std::vector<uint32_t> emitting_sides_;      // sides with emission (they shoot before any light arrives)
  std::vector<RememberedSource> remembered_;  // only in a remembered() mapping
  // Side s's GlossySource for this iteration: frozen or computed (the same bits); all zero for a
  // side of a diffuse patch.
  GlossySource glossy_source(size_t s) const {
    if (!state_.has_glossy(s)) return {};
    if (!glossy_sources_.empty()) return glossy_sources_[state_.glossy_index(s)];
    return compute_glossy_source(s, main_exitance(state_.main_radiance(s)));
  }
  // The probability of the non-cosine branch of side s's shooting: its lobe's (glossy sides) or
  // the environment's own distribution (sky sides, make_sky_ray).
  float p_glossy(size_t s) const {
    return state_.has_glossy(s) ? glossy_source(s).p_glossy : sky_branch_probability(s);
  }
  // A sky side's non-cosine share: the portal shots' p_portal plus (1 - p_portal) p_env.
  float sky_branch_probability(size_t s) const {
    const float p = world_.sky_shoot_environment_probability(), pp = world_.portal_share();
    if (!(p > 0 || pp > 0) || !world_.is_sky(RadianceState::patch_of(s))) return 0.0f;
    return pp > 0 ? pp + (1.0f - pp) * p : p;
  }
  bool make_sky_ray(size_t src, size_t src_patch, double u1r, Vec3 y, Vec3 n_y, double density_a, const UnitPoint& u,
                    TransferRay& r) const;
  bool make_portal_ray(size_t src, double u1r, const UnitPoint& u, TransferRay& r) const;
  double sky_line_density(Vec3 y, Vec3 w, float cos_y, double density_a, float pdf_w_own, size_t portal) const;
  double sky_pmf_ = 0;  // with portals: the probability that u1 chooses a sky side
  // pi Lum(M), M = Le + Ld, clamped at 0: the main part's exitance per unit area.
  static double main_exitance(Rgb main_radiance) { return kPi * std::max(0.0f, luminance(main_radiance)); }
  // make_ray after the source side was chosen (src = cdf_.sample(u[0], &u1r)).
  bool make_ray_from(size_t src, double u1r, const UnitPoint& u, TransferRay& r) const;
  // Prefetches what make_ray_from reads of side src, and what finish reads of the hit's side.
  void prefetch_source(size_t src) const;
  void prefetch_receiver(const Hit& hit) const;
};

}  // namespace metrolux
