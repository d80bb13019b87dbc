#pragma once
// The solver's settings (SolverOptions) and its method's name, apart from the driver (solver.h)
// so that the parts the driver runs (burn_in.h, transfer_chain.h) read them without including it.
#include "metrolux/solver/metropolis_chain.h"
#include "metrolux/util/bound.h"

#include <string>

namespace metrolux {

enum class SolverMethod { metropolis, shooting };
// "metropolis" / "shooting"; throws metrolux::Error for anything else.
SolverMethod parse_solver_method(const std::string& name);
const char* to_string(SolverMethod method);

// A burn-in (docs/DESIGN.md §7.4): automatic (BurnInPolicy's count, solver/burn_in.h: from the
// scene's mean albedo, at most 30% of the iterations) or a fixed number of iterations.
struct BurnIn {
  bool automatic = true;
  int iterations = 0;  // the fixed count (automatic false), in SolverOptions::kBurnInRange
  static constexpr BurnIn fixed(int n) { return {false, n}; }
  bool operator==(const BurnIn&) const = default;
};

// The solver's settings: defaults here, limits as named constants, validate() checks them all
// (the command line and scene files bind these fields through cli/settings.h).
struct SolverOptions {
  static constexpr long long kMaxRays = 1'000'000'000'000LL;  // 10^12 transfer steps
  static constexpr double kMaxSeconds = 7 * 24 * 3600.0;      // a week
  static constexpr int kMaxChains = 4096;
  static constexpr int kMaxThreads = 4096;
  static constexpr int kMaxBurnIn = 1'000'000;
  static constexpr Bound<long long> kRaysRange{1, kMaxRays};
  static constexpr Bound<double> kTimeRange{0, kMaxSeconds};  // 0: the ray budget applies
  static constexpr Bound<int> kChainsRange{1, kMaxChains};
  static constexpr Bound<int> kThreadsRange{0, kMaxThreads};            // 0: all hardware threads
  static constexpr Bound<double> kProbabilityRange{0, 1, true, false};  // (0, 1]
  static constexpr Bound<int> kBurnInRange{0, kMaxBurnIn};              // a fixed burn-in's iterations
  static constexpr Bound<double> kShareRange{0, 1, false, true};        // [0, 1)

  SolverMethod method = SolverMethod::metropolis;
  long long rays = 1'000'000;  // transfer steps (one ray each); the budget if time_seconds == 0
  double time_seconds = 0;     // > 0: run iterations until this much time has passed
  uint64_t seed = 1;
  // Independent chains; the result depends on seed and chains only. Few, long chains: a
  // chain needs many steps to mix when I varies over orders of magnitude (tiny patches).
  int chains = 4;
  int threads = 0;                    // 0: all hardware threads
  long long steps_per_iteration = 0;  // K; 0: max(patches, 16384), at most rays/40 (>= 1024)
  // Probability of an independent step (uniform, connection or gathering): the paper's 0.5
  // (paper §2.5) large steps; 0.9 since the receiver-driven proposals (docs/DESIGN.md §6.5).
  // The chain's parameters, with the chain's defaults (metropolis_chain.h, ChainParameters).
  double large_step_probability = ChainParameters{}.large_step_probability;
  double small_step_size = ChainParameters{}.small_step_size;  // edge of the small-step box, paper §2.5
  // Combine the large steps, which are uniform samples of U, with the chain by the balance
  // heuristic (Kelemen et al. 2002 §4) instead of the paper's plain b F / I. Unbiased either way;
  // it keeps large, dim patches (that the chain visits rarely) at plain-shooting accuracy.
  bool large_step_mis = true;
  // Receiver-driven proposals (docs/DESIGN.md §6.1, §6.5): small steps that keep the current source (u1 moves
  // inside its CDF interval); a share of the independent steps that are receiver-driven
  // connections or gathering steps instead of uniform points; the quantile of patch areas below which the target
  // falls off with the area (0: the paper's I).
  bool local_small_steps = true;
  double connection_share = 0.15;  // in [0, 1)
  double gathering_share = 0.15;   // in [0, 1), connection_share + gathering_share < 1
  double area_floor_quantile = 0;  // in [0, 1)
  // Receiver weights of the connections and gathering steps as the complement of what the
  // uniform share covers (connection.h, docs/DESIGN.md §6.5).
  bool receiver_complement = true;
  // The independent steps (uniform, connection, gathering, their choice) from an Owen-scrambled Sobol sequence per
  // chain (continued over the iterations) instead of the chain's pseudo-random numbers: every point still uniform, the
  // points of a chain stratified (docs/DESIGN.md §6.6). The chain start's candidates keep the
  // pseudo-random numbers.
  bool stratified_independent_steps = true;
  // The same for the steps of --method shooting (not the burn-in of a Metropolis solve): off, the
  // paper's plain shooting; `bench statue`'s shooting+qmc measures it.
  bool stratified_shooting = false;
  // Burn-in (docs/DESIGN.md §7.4): during its iterations every iteration shoots with the
  // previous iteration's estimate alone (Jacobi: converges geometrically in the mean) and their
  // averages are discarded. Default automatic.
  BurnIn burn_in;

  // Throws metrolux::Error "solver.<field> must be in <range> (got <value>)" for a value out of
  // its range (rays is checked only when time_seconds is 0, i.e. when it is the budget).
  void validate() const;
};

}  // namespace metrolux
