#pragma once
// The global-illumination solver: Metropolis iteration (paper §2, docs/DESIGN.md §4-7) and plain
// stochastic ray shooting (the paper's figure 1) on one code path. Its parts: basic_method.h
// (u -> transfer), metropolis_chain.h (the chain), transfer_chain.h (a chain's steps in an
// iteration), deposit_fold.h (deposits, the fold, the estimate of b), burn_in.h (which
// iterations are burn-in); solver.cpp drives the iterations.
#include "metrolux/solver/radiance_state.h"
#include "metrolux/solver/solver_options.h"

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace metrolux {

struct IterationStats {
  int index = 0;
  bool burn_in = false;
  long long steps = 0, rays = 0;
  double seconds = 0;          // wall time at the end of this iteration since the start
  double b = 0;                // normalisation estimate of this iteration (1 for shooting)
  double acceptance = 0;       // accepted / proposed (1 for shooting)
  double reflected_power = 0;  // Lum of sum over sides of pi*A*Ld after the iteration
  double relative_change = 0;  // sum |Lum(Ld_new - Ld_old)| A / sum Lum(Ld_new) A
};

struct SolverStats {
  SolverMethod method = SolverMethod::metropolis;
  long long steps = 0;  // transfer steps (deposit-producing rays)
  long long rays = 0;   // all rays cast, including chain re-evaluation at iteration starts
  double seconds = 0;
  double rays_per_second = 0;
  size_t patches = 0;
  int chains = 0, threads = 0, iterations = 0, burn_in_iterations = 0;
  long long large_steps = 0, accepted = 0, proposed = 0;
  double acceptance_rate = 0;
  double b = 0;                // last iteration's b
  size_t bytes_per_patch = 0;  // solver state only (solver_memory.h)
  bool interrupted = false;
  std::vector<IterationStats> per_iteration;
};

struct SolverCallbacks {
  // Called after each iteration has been folded into the state. steps = the iteration's
  // transfer steps; burn_in says if its averages are going to be discarded.
  std::function<void(const RadianceState&, const IterationStats&)> on_iteration;
  // Progress in [0, 1] (by rays or by time), called from the driving thread.
  std::function<void(double)> on_progress;
  const std::atomic<bool>* cancel = nullptr;  // set -> stop after the current chunk of steps
};

// Runs the solver on the world and returns the converged radiance state. Throws
// metrolux::Error if the scene has no emitter or options are absurd.
// start (optional, a state on this same world, e.g. a pilot solve's carried over by
// solver/auto_patches.h): the radiance the first iteration shoots with instead of emission
// alone. It is a starting point of the iteration only, like burn-in: the burn-in iterations
// still run (fewer of them: burn_in.h, kSeededStartError) and their averages, the start
// included, are discarded, so the estimator is that of a solve from scratch.
RadianceState solve(const World& world, const SolverOptions& options, SolverStats* stats = nullptr,
                    const SolverCallbacks& callbacks = {}, const RadianceState* start = nullptr);

}  // namespace metrolux
