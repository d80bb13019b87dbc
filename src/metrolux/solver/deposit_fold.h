#pragma once
// What the chains leave behind in an iteration and how it becomes the radiance the next
// iteration shoots with (docs/DESIGN.md §5.2-5.4, §7.2-7.3):
//   Deposit / record_deposit   one weighted irradiance sample on a receiving side, recorded by a
//                              chain while the radiance is frozen;
//   NormalisationEstimate      b̄, the pooled mean of I over uniform samples of U (the estimate
//                              of b = ∫ I du, docs/DESIGN.md §5.3), and b̃ for the MIS weights;
//   DepositFold                the per-side sums: folds the chains' deposits in chain order,
//                              offers representatives, and sets Ld, Ld_ind, C, C_ind.
#include "metrolux/solver/basic_method.h"
#include "metrolux/solver/radiance_state.h"
#include "metrolux/util/rng.h"

#include <cstdint>
#include <vector>

namespace metrolux {

// One deposit on a receiving side: the transfer's integrand F = E ⊙ rho(wi) / pi with two
// weights, each already divided by the sampling density of its technique (docs/DESIGN.md §5.2,
// §5.4): a per-unit-b one (the Metropolis chain's, multiplied by b̄ when folded) and an absolute
// one (shooting's, and the independent steps' own MIS part). One record serves every weight a
// transfer gets while a chain stays on it (StateDeposit). 36 bytes: the glossy receiver's extra
// fields live in a GlossyDeposit beside it (DepositBuffer), so diffuse receivers — most
// deposits — stay small.
struct Deposit {
  uint32_t side : 31;
  uint32_t glossy : 1;      // the receiver's material has a lobe: a GlossyDeposit goes with it
  float scaled_weight = 0;  // per unit b
  float absolute_weight = 0;
  Rgb main, main_ind;  // E ⊙ rho / pi (and of E_ind), unweighted
};

// The part of a deposit on a glossy receiver: C sums and the representative candidate.
struct GlossyDeposit {
  float dlum, dlum_ind;  // |Lum(E ⊙ Δa)| (and of E_ind), unweighted
  Rgb E, E_ind;          // the irradiance sample (any scale)
  Vec3 wi;               // toward where it came from
};

// A chain's deposits of one iteration: the k-th glossy deposit's GlossyDeposit is glossy[k].
// The storage is kept across iterations (clear() keeps the capacity).
struct DepositBuffer {
  std::vector<Deposit> deposits;
  std::vector<GlossyDeposit> glossy;
  void clear() {
    deposits.clear();
    glossy.clear();
  }
  bool empty() const { return deposits.empty(); }
  size_t size() const { return deposits.size(); }
  // Appends d (d.glossy is set from whether g is given).
  void push(Deposit d, const GlossyDeposit* g = nullptr) {
    d.glossy = g != nullptr;
    deposits.push_back(d);
    if (g) glossy.push_back(*g);
  }
};

// Appends the deposit of transfer t (valid) with these weights to `out`; nothing unless one of
// them is > 0.
void record_deposit(const World& world, const Transfer& t, double scaled_weight, double absolute_weight,
                    DepositBuffer& out);

// The deposits of a Metropolis chain's current state, coalesced (docs/DESIGN.md §5.2): while the
// chain stays, every step's (1 - a) weight goes to the same transfer, so the weights are summed
// here (in double) and recorded as one deposit when the chain moves or the iteration ends. The
// folded sums are those of one deposit per step up to rounding; a glossy receiver's
// representative gets one candidate of the summed value instead of several of the parts (the
// replacement rule's stationary choice, frequency times value, is the same, docs/DESIGN.md §3).
class StateDeposit {
 public:
  // A new state t (valid) that has already earned these weights (its proposal's parts).
  void start(const World& world, const Transfer& t, double scaled_weight = 0, double absolute_weight = 0);
  void add(double scaled_weight, double absolute_weight = 0) {
    scaled_ += scaled_weight;
    absolute_ += absolute_weight;
  }
  // Appends the state's summed weights as one deposit (nothing if none is > 0) and sets them to 0.
  void flush(DepositBuffer& out);

 private:
  Deposit d_{};
  GlossyDeposit g_{};
  double scaled_ = 0, absolute_ = 0;
  bool active_ = false;
};

// I summed over uniform samples of U (large steps, chain-start candidates, shooting steps); a
// sample without a transfer counts with I = 0.
struct ImportanceSum {
  double sum = 0;
  long long count = 0;
  void add(const Transfer& t) {
    ++count;
    if (t.valid) sum += t.importance;
  }
  ImportanceSum& operator+=(const ImportanceSum& o) {
    sum += o.sum;
    count += o.count;
    return *this;
  }
  double mean() const { return count > 0 ? sum / static_cast<double>(count) : 0.0; }
};

// b̄ and b̃ (docs/DESIGN.md §5.3, §5.4).
class NormalisationEstimate {
 public:
  // Takes one iteration's uniform samples and returns the b its per-unit-b deposits are scaled
  // by: for a Metropolis iteration b̄, the mean over the samples of all Metropolis iterations so
  // far, including this one; for a shooting (or burn-in) iteration 1 (its deposits are absolute).
  double add_iteration(const ImportanceSum& samples, bool metropolis);
  // b̃ for the next iteration's MIS weights: the latest b̄ after a Metropolis iteration, the
  // iteration's own mean I after a shooting one (0 before any iteration).
  double b_tilde() const { return b_tilde_; }

 private:
  ImportanceSum pooled_;
  double b_tilde_ = 0;
};

// The fold of an iteration's deposits into the state's sums and the update of the factors they
// are read with (docs/DESIGN.md §7.2, §7.3). Per iteration: begin, add per chain in chain order,
// end, update; every step costs O(what the iteration touched), never a pass over the sides.
class DepositFold {
 public:
  // Sides whose radiance is already non-zero (a carried-over start, solve()'s `start`) are
  // marked in the state's change log for reset, so that the first fold replaces their start
  // value like everyone else's instead of leaving it in place.
  explicit DepositFold(RadianceState& state);

  // Starts the fold of an iteration (add calls it if it was not called): a new epoch of the
  // state's change log, with the sums of the last one reset after a burn-in iteration (its
  // estimate is replaced by this one's, docs/DESIGN.md §7.4) or a start. Only for an iteration
  // that ran steps: update(steps = 0) keeps the estimate as it was.
  void begin(RadianceState& state);
  // Adds one chain's deposits to the sums and offers the glossy ones to the sides'
  // representatives (paper §2.4) with their value scaled to absolute by b; the replacement
  // decisions draw from fold_rng. A side reached for the first time gets its slot in the state
  // (RadianceState::slot) here, in deposit order. Call once per chain, in chain order.
  void add(const DepositBuffer& deposits, double b, Rng& fold_rng, RadianceState& state);
  // Ends the fold (update calls it if it was not called): the state's totals follow the changed
  // sums; the slots are renumbered in side order when the new ones (in fold order) have become
  // half as many as the ordered ones.
  void end(RadianceState& state);

  struct Update {
    double reflected_power = 0;  // pi * sum over sides of A Lum(Ld) after the update
    double relative_change = 0;  // sum |Lum(Ld_new - Ld_old)| A / sum Lum(Ld_new) A (below)
  };
  // Sets the factors every side's Ld, Ld_ind, C, C_ind are read with: (b * per-unit-b sum +
  // absolute sum) / n. Burn-in: n = steps (this iteration's), and the next fold starts afresh.
  // Otherwise n = all post-burn-in steps so far, this iteration's included, and the sums are kept
  // (the running average). Nothing changes if steps == 0. O(changed sides): the relative change
  // is exact over the changed sides and, for the others (whose sums did not change, only the
  // factors), exact when the two factors moved the same way (then the sum of the changes is the
  // change of the sum) and otherwise the bound |Δ(b/n)| A Lum(S_scaled) + |Δ(1/n)| A Lum(S_abs).
  Update update(RadianceState& state, double b, long long steps, bool burn_in);

 private:
  size_t sorted_slots_ = 0;  // slots in side order after the last RadianceState::sort_slots
  long long post_burn_in_steps_ = 0;
  bool reset_next_ = false;  // the last update was a burn-in one
  bool open_ = false;        // begun and not ended
};

}  // namespace metrolux
