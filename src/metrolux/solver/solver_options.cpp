// SolverOptions::validate(): the solver's settings against the limits solver_options.h names.
#include "metrolux/solver/solver_options.h"
#include "metrolux/util/error.h"

namespace metrolux {

void SolverOptions::validate() const {
  if (!(time_seconds > 0)) check_bound("solver.rays", rays, kRaysRange);
  check_bound("solver.time_seconds", time_seconds, kTimeRange);
  check_bound("solver.chains", chains, kChainsRange);
  check_bound("solver.threads", threads, kThreadsRange);
  check_bound("solver.large_step_probability", large_step_probability, kProbabilityRange);
  check_bound("solver.step_size", small_step_size, kProbabilityRange);
  check_bound("solver.connection_share", connection_share, kShareRange);
  check_bound("solver.gathering_share", gathering_share, kShareRange);
  if (!(connection_share + gathering_share < 1))
    fail(
        "solver.connection_share + solver.gathering_share must be below 1 (got {} + {}): uniform steps keep the chain "
        "ergodic",
        connection_share, gathering_share);
  check_bound("solver.area_floor_quantile", area_floor_quantile, kShareRange);
  if (!burn_in.automatic) check_bound("solver.burn_in", burn_in.iterations, kBurnInRange);
}

}  // namespace metrolux
