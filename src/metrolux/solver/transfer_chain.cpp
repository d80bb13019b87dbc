// One chain's steps in an iteration (docs/DESIGN.md §6.2-6.3, §5.4, §5.5).
#include "metrolux/solver/transfer_chain.h"

#include "metrolux/util/check.h"

#include <cmath>

namespace metrolux {

ChainTally& ChainTally::operator+=(const ChainTally& o) {
  steps += o.steps;
  rays += o.rays;
  proposed += o.proposed;
  accepted += o.accepted;
  large_steps += o.large_steps;
  uniform += o.uniform;
  return *this;
}

namespace {

constexpr int kStartCandidates = 1024;   // valid uniform candidates of the importance resampling
constexpr int kStartMaxDraws = 100000;   // draws before a chain gives up for this iteration

bool cancelled(long long step, const std::atomic<bool>* cancel) {
  return (step & 255) == 0 && cancel && cancel->load(std::memory_order_relaxed);
}

void begin_iteration(TransferChain& c) {
  c.deposits.clear();
  c.tally = ChainTally{};
}

// The chain's first state by importance resampling: among kStartCandidates valid uniform
// samples of U, one with probability proportional to I (a weighted reservoir of size 1), so that
// it starts close to the stationary density I/b. Every candidate is a uniform sample and counts
// towards b. Returns false if kStartMaxDraws draws found no valid one.
bool start_by_resampling(const BasicMethod& basic, TransferChain& c) {
  Rng& rng = c.chain.rng();
  double weight_sum = 0;
  int valid = 0;
  for (int i = 0; i < kStartMaxDraws && valid < kStartCandidates; ++i) {
    const UnitPoint u = uniform_point(rng);
    const Transfer t = basic.map(u);
    ++c.tally.rays;
    c.tally.uniform.add(t);
    if (!t.valid) continue;
    ++valid;
    weight_sum += t.importance;
    if (rng.uniform_double() * weight_sum < t.importance) c.chain.set_state(u, t, t.importance);
  }
  return valid > 0;
}

// The radiance changed: carries the state over to this iteration's mapping and re-evaluates it
// with one ray. Returns false (state cleared) if it no longer gives a transfer.
bool carry_state_over(const BasicMethod& basic, const BasicMethod* previous, TransferChain& c) {
  const UnitPoint u = previous ? basic.carry_over(c.chain.point(), *previous) : c.chain.point();
  const Transfer t = basic.map(u);
  ++c.tally.rays;
  if (!t.valid) {
    c.chain.clear_state();
    return false;
  }
  c.chain.set_state(u, t, t.importance);
  return true;
}

}  // namespace

void run_metropolis_steps(const World& world, const BasicMethod& basic, const BasicMethod* previous,
                          const MetropolisStepOptions& options, TransferChain& c, long long steps,
                          const std::atomic<bool>* cancel) {
  begin_iteration(c);
  MetropolisChain<Transfer>& chain = c.chain;
  if (chain.has_state()) carry_state_over(basic, previous, c);
  if (!chain.has_state() && !start_by_resampling(basic, c)) return;
  const double pb = options.large_step_mis ? chain.parameters().large_step_probability * options.b_tilde : 0.0;
  for (long long k = 0; k < steps; ++k) {
    if (cancelled(k, cancel)) break;
    const Proposal proposal = chain.propose();
    const Transfer proposed = basic.map(proposal.u);
    ++c.tally.rays;
    ++c.tally.steps;
    ++c.tally.proposed;
    if (proposal.large) {
      ++c.tally.large_steps;
      c.tally.uniform.add(proposed);
    }
    const double I = chain.importance();
    const double It = proposed.valid ? proposed.importance : 0.0;
    const double a = chain.acceptance(It);
    DCHECK_MSG(a >= 0 && a <= 1, "acceptance {} from I = {}, I_t = {}", a, I, It);
    // Rejected samples reused (paper §1.1): (1 - a) on the current state, a on the proposal,
    // each divided by its density; with large-step MIS the balance-heuristic mixture of the
    // chain's I/b and the large steps' p_large, plus the large step's own absolute part
    // (docs/DESIGN.md §5.4; pb = 0 gives the paper's plain b F / I).
    record_deposit(world, chain.sample(), (1.0 - a) / (I + pb), true, c.deposits);
    if (a > 0) record_deposit(world, proposed, a / (It + pb), true, c.deposits);
    if (proposal.large && proposed.valid && pb > 0)
      record_deposit(world, proposed, options.b_tilde / (It + pb), false, c.deposits);
    if (chain.accept_or_reject(proposal, proposed, It, a)) ++c.tally.accepted;
  }
}

void run_shooting_steps(const World& world, const BasicMethod& basic, TransferChain& c, long long steps,
                        const std::atomic<bool>* cancel) {
  begin_iteration(c);
  Rng& rng = c.chain.rng();
  for (long long k = 0; k < steps; ++k) {
    if (cancelled(k, cancel)) break;
    const Transfer t = basic.map(uniform_point(rng));
    ++c.tally.rays;
    ++c.tally.steps;
    ++c.tally.proposed;
    ++c.tally.accepted;
    ++c.tally.large_steps;
    c.tally.uniform.add(t);  // shooting samples are uniform in U too: their mean I is b (for b̃)
    if (t.valid) record_deposit(world, t, 1.0, false, c.deposits);
  }
}

}  // namespace metrolux
