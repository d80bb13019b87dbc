#pragma once
// Which of the first iterations are burn-in (docs/DESIGN.md §7.4): they shoot with the previous
// iteration's estimate alone (plain shooting, Jacobi) and their averages are discarded.
//
//   explicit   SolverOptions::burn_in_iterations >= 0: that many;
//   automatic  SolverOptions::burn_in_iterations < 0: ceil(ln 1e-3 / ln albedo) iterations (the
//              Jacobi error falls like albedo^k), in [1, 40] (40 if albedo is 0 or >= 1), and
//              at most 30% of the expected iterations. With a ray budget the expected count is
//              rays / K, known at the start. With a time budget it is not: the first iteration is
//              burn-in and the count is fixed after it, from its duration (at least 1).
#include "metrolux/solver/solver.h"

namespace metrolux {

// Area-weighted mean of Lum(kd + ks) over the patches (0 for an empty world).
double mean_albedo(const World& world);

// The automatic count for a scene of mean albedo `albedo` expected to run
// `expected_iterations` iterations (see above).
int automatic_burn_in(double albedo, long long expected_iterations);

class BurnInPolicy {
 public:
  // steps_per_iteration: K of the run (for the expected iteration count of a ray budget).
  BurnInPolicy(const SolverOptions& options, double albedo, long long steps_per_iteration);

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
  double time_budget_seconds_ = 0;
  bool decided_ = true;
  int count_ = 0;
};

}  // namespace metrolux
