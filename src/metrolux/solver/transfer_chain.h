#pragma once
// One chain's share of one iteration, with the radiance frozen (docs/DESIGN.md §6, §5.2-5.5):
// the Metropolis chain of metropolis_chain.h driven by the basic method, recording its deposits
// (deposit_fold.h) and counting what it did; or, for plain shooting and burn-in, independent
// uniform samples from the same chain's random numbers.
#include "metrolux/solver/basic_method.h"
#include "metrolux/solver/connection.h"
#include "metrolux/solver/deposit_fold.h"
#include "metrolux/solver/metropolis_chain.h"
#include "metrolux/solver/solver_options.h"
#include "metrolux/solver/stratified_sequence.h"

#include <atomic>
#include <optional>
#include <vector>

namespace metrolux {

// What a chain did in an iteration.
struct ChainTally {
  long long steps = 0;  // transfer steps (each may deposit)
  long long rays = 0;   // rays cast: one per step (two per gathering step) plus chain (re)starts
  long long proposed = 0, accepted = 0, large_steps = 0;  // shooting: every step all three
  ImportanceSum uniform;                                  // I over the uniform samples of U (for b̄ and b̃)
  ChainTally& operator+=(const ChainTally& o);
};

struct TransferChain {
  MetropolisChain<Transfer> chain;  // chain k: Rng(seed, k)
  DepositBuffer deposits;           // this iteration's, in step order
  ChainTally tally;                 // this iteration's
  // Its stratified sequence (docs/DESIGN.md §6.6): made at the first stratified iteration from the
  // chain's Rng, continued over the iterations that follow.
  std::optional<StratifiedSequence> sequence;
};

struct MetropolisStepOptions {
  bool large_step_mis = true;  // combine the large steps by the balance heuristic (§5.4)
  double b_tilde = 0;          // b̃ of the MIS weights
  // Small steps move u1 inside the current source's CDF interval (docs/DESIGN.md §6.1).
  bool local_small_steps = false;
  // Receiver-driven proposals and the chain's target (connection.h); nullptr: the paper's
  // uniform large steps and target I.
  const ReceiverConnection* connection = nullptr;
  // Shares of the independent steps that are connections and gathering steps (the rest are
  // uniform in U); 0 without a connection.
  double connection_share = 0, gathering_share = 0;
  // Independent steps from the chain's stratified sequence instead of its pseudo-random numbers
  // (stratified_sequence.h; the chain start's candidates keep the Rng).
  bool stratified = false;
};

// The step options of `o` (the solver's) for an iteration with this b̃ and connection.
MetropolisStepOptions metropolis_step_options(const SolverOptions& o, double b_tilde,
                                              const ReceiverConnection* connection);

// Starts the iteration for chain c (clears deposits and tally), then runs `steps` Metropolis
// steps on `basic` (MetropolisChain::run_steps, the loop its unit tests check): an independent step with probability
// large_step_probability (uniform in U, or a connection, docs/DESIGN.md §6.5), else a small step. A chain with a state
// carries it over from `previous` (the last iteration's mapping, if that iteration was a Metropolis one; else nullptr)
// and re-evaluates it with one ray; a chain without one (or whose state lost its transfer) starts by importance
// resampling (docs/DESIGN.md §6.3) and, if no transfer is found at all, does no steps. Checks `cancel` every 256 steps.
void run_metropolis_steps(const World& world, const BasicMethod& basic, const BasicMethod* previous,
                          const MetropolisStepOptions& options, TransferChain& c, long long steps,
                          const std::atomic<bool>* cancel);

// Starts the iteration for chain c, then runs `steps` plain-shooting steps (docs/DESIGN.md §5.5):
// uniform points of U (with `stratified`, the points of the chain's stratified sequence,
// docs/DESIGN.md §6.6), each deposit absolute with weight 1. Checks `cancel` every 256 steps.
void run_shooting_steps(const World& world, const BasicMethod& basic, TransferChain& c, long long steps,
                        bool stratified, const std::atomic<bool>* cancel);

}  // namespace metrolux
