#pragma once
// The Metropolis chain over the unit cube U = [0,1)^4 (paper §1.1 and §2.5, docs/DESIGN.md §6):
// its state, the proposals (large and small steps) and the accept/reject decision. It knows
// nothing of rays or patches: the caller maps a proposed point to its importance I (the basic
// method, docs/DESIGN.md §4-5) and hands back the evaluation, which the chain caches with the
// state — the radiance is frozen during an iteration, so I of the current state is not
// recomputed. In the spirit of pbrt-v4's MLTSampler (primary-sample space, large steps with a
// fixed probability), but with the paper's box-shaped small steps.
//
// Both proposal kinds are symmetric, T(u -> v) = T(v -> u): a large step is uniform on U
// whatever u is, a small step is a uniform box of edge s centred on u, wrapped around the
// cube (a torus, so the box is the same seen from either end). The acceptance probability
// a = min(1, I(v) / I(u)) is therefore the Metropolis-Hastings ratio, and the chain is in
// detailed balance with the density I / ∫I (tests/solver/metropolis_chain_test.cpp checks the
// histogram against the target by chi-square).
//
// Random numbers: a proposal draws one float (large or small) and then four doubles; a decision
// draws one double. Always the same count, from the chain's own Rng, in this order, so that a
// chain is a deterministic function of its seed.
#include "metrolux/solver/unit_point.h"
#include "metrolux/util/check.h"
#include "metrolux/util/rng.h"

#include <algorithm>

namespace metrolux {

// Four independent uniform doubles in [0, 1).
UnitPoint uniform_point(Rng& rng);

// Uniform perturbation of u in a box of edge `size` (0 < size <= 1) centred on u, each
// coordinate wrapped around [0, 1) (x - floor(x); a result that rounds to 1 becomes 0). Draws
// four doubles.
UnitPoint perturb(const UnitPoint& u, double size, Rng& rng);

// The patch-local small step (docs/DESIGN.md §6.1): like perturb, but u[0] moves inside the
// interval [lo, lo + width) of [0, 1) that contains it (lo <= u[0] < lo + width <= 1),
// wrapped around that interval: u[0] = lo + width * wrap((u[0] - lo)/width + (ξ - ½) size).
// A translation of the interval's torus, so symmetric too; for the solver the interval is the
// current source's CDF interval, so the source stays and only the point and direction move.
// Draws four doubles.
UnitPoint perturb_in_interval(const UnitPoint& u, double lo, double width, double size, Rng& rng);

// a = min(1, proposed / current) for a current importance > 0 and a proposed one >= 0.
inline double acceptance_probability(double current_importance, double proposed_importance) {
  return std::min(1.0, proposed_importance / current_importance);
}

// The acceptance of an independent proposal (an independence sampler, docs/DESIGN.md §6.5): a
// point v drawn with density Q(v) whatever the state u is, so the Metropolis-Hastings ratio is
// (I(v) / Q(v)) / (I(u) / Q(u)). For Q = 1 (the paper's uniform large steps) this is
// acceptance_probability. current_importance and both densities > 0, proposed_importance >= 0.
inline double independent_acceptance(double current_importance, double current_density, double proposed_importance,
                                     double proposed_density) {
  if (!(proposed_importance > 0)) return 0.0;
  return std::min(1.0, (proposed_importance * current_density) / (current_importance * proposed_density));
}

struct ChainParameters {
  double large_step_probability = 0.5;  // paper §2.5, in (0, 1]
  double small_step_size = 0.1;         // edge of the small-step box, paper §2.5, in (0, 1]
};

struct Proposal {
  UnitPoint u{};
  bool large = false;  // true: uniform on U, independent of the state
};

// Sample: what the caller's target makes of a point (for the solver, the Transfer of the basic
// method). The chain stores a copy with the state.
template <typename Sample>
class MetropolisChain {
 public:
  MetropolisChain() = default;
  MetropolisChain(Rng rng, const ChainParameters& parameters) : rng_(rng), parameters_(parameters) {}

  Rng& rng() { return rng_; }
  const ChainParameters& parameters() const { return parameters_; }

  bool has_state() const { return has_state_; }
  const UnitPoint& point() const { return u_; }
  const Sample& sample() const { return sample_; }
  double importance() const { return importance_; }  // I of the state (> 0)

  // Sets the state (a chain start, or a state carried over to a new target): importance > 0.
  void set_state(const UnitPoint& u, const Sample& sample, double importance) {
    CHECK_MSG(importance > 0, "a chain state needs a positive importance (got {})", importance);
    u_ = u;
    sample_ = sample;
    importance_ = importance;
    has_state_ = true;
  }
  void clear_state() { has_state_ = false; }

  // A large step with probability large_step_probability, else a small step around the state.
  Proposal propose() {
    Proposal p;
    p.large = rng_.uniform() < parameters_.large_step_probability;
    p.u = p.large ? uniform_point(rng_) : perturb(u_, parameters_.small_step_size, rng_);
    return p;
  }

  // min(1, proposed_importance / importance()); proposed_importance is 0 for a point the target
  // rejects (no transfer).
  double acceptance(double proposed_importance) const {
    return acceptance_probability(importance_, proposed_importance);
  }

  // Draws one uniform number; below `acceptance` the chain moves to the proposal (whose
  // evaluation is `sample` with importance `proposed_importance`). Returns true if it moved.
  bool accept_or_reject(const Proposal& proposal, const Sample& sample, double proposed_importance,
                        double acceptance) {
    if (!(rng_.uniform_double() < acceptance)) return false;
    set_state(proposal.u, sample, proposed_importance);
    return true;
  }

 private:
  Rng rng_;
  ChainParameters parameters_;
  UnitPoint u_{};
  Sample sample_{};
  double importance_ = 0;
  bool has_state_ = false;
};

}  // namespace metrolux
