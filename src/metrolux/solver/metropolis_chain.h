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
// Random numbers: each step draws one float (large or small) from the chain's own Rng, the
// proposal's numbers (the target's: for the paper's steps four doubles) and one double for the
// decision, in the order run_steps gives, so that a chain is a deterministic function of its seed
// and of its target.
#include "metrolux/solver/unit_point.h"
#include "metrolux/util/check.h"
#include "metrolux/util/rng.h"

#include <algorithm>
#include <array>
#include <span>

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

// The chain's two parameters (paper §2.5). One default, which the solver's options take
// (SolverOptions): independent steps with probability 0.9 (the paper's 0.5, §2.5, became 0.9 with
// the receiver-driven independent proposals: docs/DESIGN.md §6.1, §10) and small-step boxes of
// edge 0.1.
struct ChainParameters {
  double large_step_probability = 0.9;  // in (0, 1]
  double small_step_size = 0.1;         // edge of the small-step box, in (0, 1]
};

// A proposal as its target evaluated it: the point, what the target makes of it (for the solver,
// the Transfer of the basic method), its importance I (0 where the target rejects the point) and
// its density Q as an independent proposal (1 for the paper's uniform large steps).
template <typename Sample>
struct ChainCandidate {
  UnitPoint u{};
  Sample sample{};
  double importance = 0;
  double density = 1;
};

// One step as the chain made it, handed to the target's record() after the decision.
struct ChainStep {
  bool independent = false;  // an independent (large) step, else a small step
  double importance = 0;     // I of the state the step started from (> 0)
  double density = 1;        // Q of that state
  double acceptance = 0;     // a, in [0, 1]
  bool moved = false;        // the chain moved to the proposal
};

// The chain's state and its step loop (run_steps). Sample: what the target makes of a point; the
// chain stores a copy with the state.
template <typename Sample>
class MetropolisChain {
 public:
  using Candidate = ChainCandidate<Sample>;

  MetropolisChain() = default;
  MetropolisChain(Rng rng, const ChainParameters& parameters) : rng_(rng), parameters_(parameters) {}

  Rng& rng() { return rng_; }
  const ChainParameters& parameters() const { return parameters_; }

  bool has_state() const { return has_state_; }
  const UnitPoint& point() const { return state_.u; }
  const Sample& sample() const { return state_.sample; }
  double importance() const { return state_.importance; }  // I of the state (> 0)
  double density() const { return state_.density; }        // Q of the state as an independent proposal

  // Sets the state (a chain start, or a state carried over to a new target): importance > 0.
  void set_state(const UnitPoint& u, const Sample& sample, double importance, double density = 1) {
    CHECK_MSG(importance > 0, "a chain state needs a positive importance (got {})", importance);
    state_ = Candidate{u, sample, importance, density};
    has_state_ = true;
  }
  void clear_state() { has_state_ = false; }

  // The acceptance of `p` from the state: for an independent proposal the Metropolis-Hastings
  // ratio with densities, min(1, (I_p / Q_p) / (I / Q)) (docs/DESIGN.md §6.5); for a small step,
  // which is symmetric, min(1, I_p / I).
  double acceptance(const Candidate& p, bool independent) const {
    return independent ? independent_acceptance(state_.importance, state_.density, p.importance, p.density)
                       : acceptance_probability(state_.importance, p.importance);
  }

  // The chain's steps (docs/DESIGN.md §6.2), which the solver runs and the unit tests check: in
  // blocks of kBlock steps, first which steps of the block are independent (one float each from
  // the chain's Rng, below large_step_probability) with each independent step's numbers drawn
  // right after its choice (target.draw_independent), then the block's independent proposals
  // evaluated together (target.map_independent, which may batch its rays), then the steps in
  // order: a small step drawn and evaluated from the state it finds (target.small_step), the
  // acceptance, one double of the Rng for the decision, and target.record. Requires a state.
  //
  // Target provides (Candidate: any type with ChainCandidate's members u, sample, importance,
  // density):
  //   bool stop(long long step)             at each block start (step = steps done): true ends
  //   void draw_independent(size_t i, Rng&)  the numbers of block step i's independent proposal
  //   void map_independent(std::span<const bool> independent)   evaluates the block's ones
  //   Candidate& independent(size_t i)      block step i's evaluated independent proposal
  //   Candidate& small_step(const MetropolisChain&, Rng&)        a small step, drawn and evaluated
  //   void record(const ChainStep&, const Candidate&)           the step, after the decision
  template <size_t kBlock, typename Target>
  void run_steps(long long steps, Target& target) {
    CHECK_MSG(has_state_, "run_steps needs a chain state");
    std::array<bool, kBlock> independent{};
    for (long long k0 = 0; k0 < steps; k0 += static_cast<long long>(kBlock)) {
      if (target.stop(k0)) break;
      const size_t n = static_cast<size_t>(std::min<long long>(static_cast<long long>(kBlock), steps - k0));
      for (size_t i = 0; i < n; ++i) {
        independent[i] = rng_.uniform() < parameters_.large_step_probability;
        if (independent[i]) target.draw_independent(i, rng_);
      }
      target.map_independent(std::span<const bool>(independent.data(), n));
      for (size_t i = 0; i < n; ++i) {
        auto& p = independent[i] ? target.independent(i) : target.small_step(*this, rng_);
        ChainStep step{independent[i], state_.importance, state_.density, 0.0, false};
        step.acceptance = acceptance(p, step.independent);
        DCHECK_MSG(step.acceptance >= 0 && step.acceptance <= 1, "acceptance {} from I = {}, I_p = {}", step.acceptance,
                   state_.importance, p.importance);
        step.moved = rng_.uniform_double() < step.acceptance;
        if (step.moved) set_state(p.u, p.sample, p.importance, p.density);
        target.record(step, p);
      }
    }
  }

 private:
  Rng rng_;
  ChainParameters parameters_;
  Candidate state_{};
  bool has_state_ = false;
};

}  // namespace metrolux
