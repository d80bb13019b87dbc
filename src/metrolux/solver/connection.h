#pragma once
// Receiver-driven proposals for the Metropolis chain (docs/DESIGN.md §6.5; the paper's own
// future work, §4: "combines ray shooting, ray gathering and connecting the shooter and the
// receiver ... by multiple importance sampling"). Ray shooting mimics the source and the
// geometric factor, not the receiver; a *connection* picks the receiver first:
//
//   1. a receiving side i with probability q_i (below), a point x uniform on its triangle;
//   2. a source side j and a point y on it exactly as the basic method does (u1, u2: P_j / A_j);
//   3. w = (x - y)/|x - y|; the basic method's point u' that shoots from y along w through its
//      cosine part: u' = (u1, u2, p_glossy + (1 - p_glossy) (1 - cos²θ_y), φ / 2π).
//
// A *gathering* step picks the receiver the same way, then a cosine direction from x; the ray
// finds y on side j, and u' is the point of U that shoots from y back to x. Its density in U is
//
//   q_g(u) = (q_i / A_i)(cos θ_x / π)(cos θ_y / r²) / ((P_j / A_j) p_cos(w) cos θ_x / r²)
//          = q_i A_j / (A_i P_j (1 - p_glossy_j))
//
// bounded where connections are not: transfers between nearby small patches (a statue's own
// inter-reflection), whose connection density falls like r².
//
// Mapped by the basic method (one ray), u' gives the pair (y, x) if nothing is in between
// (else the proposal is void: the chain stays, which is always in detailed balance). In U the
// density of u' is the pair density divided by the basic method's Jacobian for the cosine part,
//
//   q_c(u) = (q_i / A_i)(P_j / A_j) / ((P_j / A_j) p_cos(w) cos θ_x / r²) = q_i r² / (A_i p_cos(w) cos θ_x)
//
// (A_i the triangle's area; 0 where u chose the lobe), so 1/A_i of the importance cancels: a
// tiny receiver is proposed as often as its share of ∫I says. The chain's independent steps draw
// from the mixture Q(u) = s + (1 - s) q_c(u) (s: the share of uniform steps, which keep the
// chain ergodic), accept with min(1, (I(u')/Q(u')) / (I(u)/Q(u))) (an independence sampler:
// Metropolis-Hastings with the proposal density in the ratio), and estimate b = ∫ I du by the
// mean of I/Q over them.
//
// q_i ∝ f_i (Lum(Ld_i) + c Lum(kd_i + ks_i)): the receiver's share of ∫I is about Lum(Ld_i)
// (its reflected radiance, not its power: I grows like 1/A_i), and the albedo term (a third of
// the total) covers receivers the radiance estimate has not reached yet. f_i is the importance's
// area factor (below).
//
// The complement (docs/DESIGN.md §6.5). The independent steps are a mixture whose uniform share
// s_u already lands on receiver i in proportion to its received power, A_i Lum(Ld_i), i.e. with
// s_u A_i / Ā times its share of ∫I (Ā = Σ A Lum(Ld) / Σ Lum(Ld)): large patches are nearly
// covered by it, small ones not at all. Given s_u, each weight above is multiplied by
// max(kMinComplement, 1 - s_u A_i / Ā), so that the receiver-driven steps go where the uniform
// ones do not and the mixture Q comes close to I / b on small and large patches alike (the chain
// then mixes like independent sampling, and I/Q, which b̄ averages, is flat). Any weights give
// exact densities; these only make them better. The weights are a WeightDistribution
// (math/weight_distribution.h, docs/DESIGN.md §7.3): flat (few sides, or many changed), every
// side's weight computed at every rebuild from its Ld; or a WeightTree with the columns
// f_i c kd-albedo, f_i Lum(S_scaled), f_i Lum(S_absolute), the coefficients c, b/n, 1/n and the
// complement as the multiplier, where a rebuild updates the sides the iteration changed. The complement's s_u / Ā could
// be frozen until it moves by more than kRefreeze (then every weight is recomputed); kRefreeze = 0 recomputes the
// complement of every side whenever s_u / Ā moves at all, i.e. every Metropolis iteration (O(sides), the one
// per-iteration pass over all sides left): a frozen value changed no mean but moved fixed-seed tests (docs/RESULTS.md,
// the lazy update), and there was no time to show it harmless.
//
// The area floor. With area_floor_quantile > 0 the chain's target is I(u) min(1, A_i / A_c),
// A_c the given quantile of the patch areas: below A_c receivers are sampled like plain
// shooting does (in proportion to area), which bounds the target where it is most peaked. Any
// positive target gives an unbiased estimator as long as deposits are divided by it.
#include "metrolux/solver/basic_method.h"
#include "metrolux/util/rng.h"

#include <array>
#include <span>
#include <vector>

namespace metrolux {

class ReceiverConnection {
 public:
  // Frozen for one iteration, like `basic` (whose source CDF and lobe probabilities it reuses).
  // area_floor_quantile in [0, 1): 0 switches the floor off. uniform_share in [0, 1): the share
  // s_u of the independent steps that are uniform in U; the receiver weights are then the
  // complement of what those cover (below; 0: the plain weights).
  ReceiverConnection(const World& world, const RadianceState& state, const BasicMethod& basic,
                     double area_floor_quantile, double uniform_share = 0);
  // Freezes it again from the state and `basic` as they are now (a later iteration's), reusing
  // the receiver distribution's storage: the sides the state's change log names (if it is one
  // epoch on from the last rebuild, else every side), and the global factors.
  void rebuild();
  // How far (relative) the live s_u / Ā may move from the frozen one before the complement is
  // recomputed for every side (0: whenever it moves).
  static constexpr double kRefreeze = 0.0;

  // min(1, A_i / A_c) of receiving side i (1 without a floor).
  double area_factor(uint32_t side) const {
    return floor_area_ > 0 ? std::min(1.0, area_[side / 2] / floor_area_) : 1.0;
  }
  // The chain's target at transfer t: I(u) area_factor (0 for an invalid transfer).
  double target(const Transfer& t) const { return t.valid ? t.importance * area_factor(t.side) : 0.0; }

  // q_c(u) and q_g(u) of the transfer t = map(u) (0 if t is invalid or u chose the lobe): the
  // one-technique cases of receiver_driven_density.
  double connection_density(const Transfer& t) const;
  double gathering_density(const Transfer& t) const;
  // connection_share q_c(u) + gathering_share q_g(u) in one pass (the receiver's pmf and area
  // read once: this is evaluated at every proposal).
  double receiver_driven_density(const Transfer& t, double connection_share, double gathering_share) const;
  // Starts loading what receiver_driven_density reads of t's receiver (its pmf and area; a
  // prefetch, no effect on any result): a block of proposals prefetches all before evaluating.
  void prefetch_density(const Transfer& t) const;

  // The numbers of one receiver-driven draw, each uniform in [0, 1): the receiver, the point on
  // it (two), and the source point or the gathering direction (two).
  using Numbers = std::array<double, 5>;
  // A connection from the numbers v. Returns false if it is void before any ray (y in a buried
  // part, w below either side's horizon); else u is the proposal and `side` the receiving side
  // it must reach (map(u).side == side, or the proposal is void).
  bool sample(const Numbers& v, UnitPoint& u, uint32_t& side) const { return sample_one(v, false, u, side); }
  // A gathering step from the numbers v (one ray); as sample().
  bool sample_gathering(const Numbers& v, UnitPoint& u, uint32_t& side) const { return sample_one(v, true, u, side); }

  // One draw of a block (sample_many): the numbers and the technique in; out, whether it gave a
  // proposal (`ok`), and if so the proposal u and the receiving side it must reach.
  struct Draw {
    Numbers v{};
    bool gathering = false;
    bool ok = false;
    UnitPoint u{};
    uint32_t side = 0;
  };
  // Up to kBatch draws at once, each as sample() (or sample_gathering()) gives it, bit for bit:
  // the receivers and the connections' sources found first with their data prefetched, the
  // gathering rays cast together (RayCaster::intersect_many), then the gathering hits' sources
  // prefetched before their points of U are computed (docs/DESIGN.md §6.2).
  static constexpr size_t kBatch = BasicMethod::kBatch;
  void sample_many(std::span<Draw> draws) const;

  bool can_sample() const { return !receivers_.empty(); }
  // Bytes per patch of its containers as allocated (the receiver CDF and the patch areas).
  double bytes_per_patch() const;
  double floor_area() const { return floor_area_; }

 private:
  const World& world_;
  const RadianceState& state_;
  const BasicMethod& basic_;
  // The point of U that shoots from y (barycentrics b1, b2 of source side src) along w through
  // the cosine part; false if src carries no power or w is below its horizon.
  bool shooting_point(size_t src, float b1, float b2, const Vec3& w, UnitPoint& u) const;
  // A uniform point x (barycentrics xb1, xb2 of the uniform triangle sampling) on receiving side
  // `side`, with that triangle's geometry; false if x lies in a buried part (open_area.h). Both
  // receiver-driven techniques start here, after the side was drawn by the receivers'
  // distribution.
  bool receiver_point(uint32_t side, double xb1, double xb2, PatchGeometry& gx, Vec3& x) const;
  // The rest of a connection once its receiver point x (on gx) and its source side src (and u1
  // rescaled, u1r) are known: d.u; false if void.
  bool connect(const Draw& d, const PatchGeometry& gx, const Vec3& x, size_t src, double u1r, UnitPoint& u) const;
  // The gathering ray from x on receiving side `side`, direction by the numbers (d1, d2); false
  // if there is none.
  bool gathering_ray(uint32_t side, const Vec3& x, double d1, double d2, Ray& ray) const;
  // One draw by sample_many.
  bool sample_one(const Numbers& v, bool gathering, UnitPoint& u, uint32_t& side) const;
  // Starts loading what the draws read of side s (triangle, frame, open fraction).
  void prefetch_side(size_t s) const;

  // The complement max(kMinComplement, 1 - alpha A_i) of receiving side i (1 for alpha = 0).
  struct Complement {
    const float* area = nullptr;  // per patch
    double alpha = 0;             // s_u / Ā, frozen
    double operator()(size_t s) const;
  };
  using ReceiverDistribution = WeightDistribution<Complement>;
  ReceiverDistribution receivers_;
  // The flat form: every side's weight from its Ld, the complement and the albedo term (O(sides)).
  void rebuild_flat();
  // The tree form: every side (the first tree build, or !from_log) or the sides the log names,
  // then the complement (every side's, when it moved) and the coefficients.
  void rebuild_tree(bool from_log);
  // Side s's columns in the tree form from the state as it is now (all 0 for a side that
  // receives nothing).
  ReceiverDistribution::Columns receiver_columns(size_t s) const;
  // Adds (sign +1) or removes (-1) side s's columns c to the radiance totals.
  void add_to_totals(size_t s, const ReceiverDistribution::Columns& c, double sign);
  uint64_t epoch_ = 0;
  bool built_ = false;
  // Over the receiving sides: Σ f Lum(S_scaled), Σ f Lum(S_abs) and the same times the area, as
  // the tree's columns hold them; Σ albedo weight.
  std::array<double, 4> totals_{};
  double albedo_sum_ = 0;
  std::vector<float> area_;              // per patch: the triangle's area
  std::vector<double> material_albedo_;  // per material: Lum(kd + ks)
  double uniform_share_ = 0;
  double floor_area_ = 0;
};

}  // namespace metrolux
