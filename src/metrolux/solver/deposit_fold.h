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
  uint32_t glossy : 1;       // the receiver's material has a lobe: a GlossyDeposit goes with it
  float scaled_weight = 0;   // per unit b
  float absolute_weight = 0;
  Rgb main, main_ind;        // E ⊙ rho / pi (and of E_ind), unweighted
};

// The part of a deposit on a glossy receiver: C sums and the representative candidate.
struct GlossyDeposit {
  float dlum, dlum_ind;     // |Lum(E ⊙ Δa)| (and of E_ind), unweighted
  Rgb E, E_ind;             // the irradiance sample (any scale)
  Vec3 wi;                  // toward where it came from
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

class DepositFold {
 public:
  // Empty sums. Sides whose radiance is already non-zero (a carried-over start, solve()'s
  // `start`) have slots in the state, and every slot is visited by the update, so that the first
  // update replaces their start value like everyone else's instead of leaving it in place.
  explicit DepositFold(const RadianceState& state);

  // Adds one chain's deposits to the sums and offers the glossy ones to the sides'
  // representatives (paper §2.4) with their value scaled to absolute by b; the replacement
  // decisions draw from fold_rng. A side reached for the first time gets its slot in the state
  // (RadianceState::slot) here, in deposit order. Call once per chain, in chain order.
  void add(const DepositBuffer& deposits, double b, Rng& fold_rng, RadianceState& state);

  struct Update {
    double reflected_power = 0;  // pi * sum over sides of A Lum(Ld) after the update
    double relative_change = 0;  // sum |Lum(Ld_new - Ld_old)| A / sum Lum(Ld_new) A
  };
  // Sets the Ld, Ld_ind, C, C_ind of every side with a slot from the sums (a side without one
  // has never been reached: zero): (b * per-unit-b sum + absolute sum) / n. Burn-in: n = steps
  // (this iteration's), then the sums start afresh. Otherwise n = all post-burn-in steps so far,
  // this iteration's included, and the sums are kept (the running average). Nothing changes if
  // steps == 0. Runs with tbb::parallel_for in the caller's task arena, over fixed blocks of
  // slots whose partial sums are added in block order: the result does not depend on the thread
  // count.
  Update update(RadianceState& state, double b, long long steps, bool burn_in);

  // Bytes per patch of the sums of a world of `patches` patches of which `glossy_patches` are
  // glossy (RadianceState's glossy index), with `reached_sides_per_patch` sides per patch
  // reached, and per-unit-b sums (`scaled`: a Metropolis solve) or only absolute ones (shooting).
  static double bytes_per_patch(size_t patches, size_t glossy_patches, double reached_sides_per_patch, bool scaled);
  // The same from this fold's containers as allocated (their capacity), per patch of `patches`.
  double bytes_per_patch(size_t patches) const;

 private:
  struct Sums {
    Rgbd main, main_ind;
    void add(const Deposit& d, float w) {
      main += d.main * w;
      main_ind += d.main_ind * w;
    }
  };
  // The C sums, for the sides of glossy patches only (by RadianceState::glossy_index).
  struct GlossySums {
    double c = 0, c_ind = 0;          // per unit b
    double c_abs = 0, c_ind_abs = 0;  // absolute
  };
  // By slot. Burn-in: this iteration's; afterwards: all post-burn-in steps. The per-unit-b sums
  // exist only once a per-unit-b deposit has been folded (never in a shooting solve), and then
  // for every slot.
  ChunkedVector<Sums> absolute_, scaled_;
  std::vector<GlossySums> glossy_sums_;
  std::vector<double> partials_;  // the update's per-block (change, power)
  size_t sorted_slots_ = 0;       // slots in side order after the last RadianceState::sort_slots
  long long post_burn_in_steps_ = 0;
};

}  // namespace metrolux
