#pragma once
// Which of the first iterations are burn-in (docs/DESIGN.md §7.4): they shoot with the previous
// iteration's estimate alone (plain shooting, Jacobi) and their averages are discarded.
//
//   fixed      SolverOptions::burn_in = BurnIn::fixed(n): n iterations;
//   automatic  SolverOptions::burn_in automatic (the default): ceil(ln 1e-3 / ln albedo) iterations (the
//              Jacobi error falls like albedo^k), in [1, 40] (40 if albedo is 0 or >= 1), and
//              at most 30% of the expected iterations. With a ray budget the expected count is
//              rays / K, known at the start. With a time budget it is not: the first iteration is
//              burn-in and the count is fixed after it, from its duration (at least 1).
//   seeded     a solve that starts from a carried-over state (solve()'s `start`, the pilot of
//              solver/auto_patches.h) starts with a relative error start_error instead of 1
//              (emission alone): ceil(ln(1e-3 / start_error) / ln albedo) iterations bring it
//              to the same 1e-3, with the same limits.
#include "metrolux/solver/solver_options.h"
#include "metrolux/world/world.h"

namespace metrolux {

// The relative error assumed for a carried-over start (a pilot's solution on coarser patches,
// each patch inheriting its parent's radiance). On the quad room (tests/solver/auto_patches_test)
// its power-weighted relative L1 distance to a converged solution is 0.024 over regions (a
// material's sides facing one way) and 0.16 per patch, most of that the pilot's per-patch noise,
// which one transport step averages away (docs/DESIGN.md §2.1). The Jacobi burn-in shrinks the
// rest like albedo^k.
inline constexpr double kSeededStartError = 0.1;

// Area-weighted mean of Lum(kd + ks) over the patches (0 for an empty world).
double mean_albedo(const World& world);

// The automatic count for a scene of mean albedo `albedo` expected to run
// `expected_iterations` iterations, starting at relative error start_error in (0, 1] (see above).
int automatic_burn_in(double albedo, long long expected_iterations, double start_error = 1);

class BurnInPolicy {
 public:
  // steps_per_iteration: K of the run (for the expected iteration count of a ray budget).
  // start_error: 1 for a solve from scratch, kSeededStartError for a carried-over start.
  BurnInPolicy(const SolverOptions& options, double albedo, long long steps_per_iteration, double start_error = 1);

  // True if iteration `iteration` (0-based) is burn-in. With the count still to be decided (time
  // budget, before the first iteration ended) only iteration 0 is asked about, and it is.
  bool is_burn_in(int iteration) const { return decided_ ? iteration < count_ : true; }

  // Call when an iteration has ended, with the seconds since the solve started: decides the
  // count of an automatic burn-in under a time budget after the first iteration.
  void iteration_ended(double elapsed_seconds);

  // Burn-in iterations among the first `iterations_run` (for stats).
  int count_among(int iterations_run) const;

 private:
  double albedo_ = 0;
  double start_error_ = 1;
  double time_budget_seconds_ = 0;
  bool decided_ = true;
  int count_ = 0;
};

}  // namespace metrolux
