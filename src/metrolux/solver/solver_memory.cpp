#include "metrolux/solver/solver_memory.h"

#include "metrolux/solver/deposit_fold.h"
#include "metrolux/solver/radiance_state.h"

namespace metrolux {

size_t solver_bytes_per_patch() {
  // Per side, a double and a float (the power and the lobe probability) in the source densities
  // and in each of the two mappings that live at once (this iteration's and the previous one's,
  // solver.cpp; their CDF guide tables add a fraction of a byte). The solve's own stats report
  // the figure from the allocated containers (SolverStats::bytes_per_patch).
  constexpr size_t basic_method_per_patch = 3 * 2 * (sizeof(double) + sizeof(float));
  return RadianceState::bytes_per_patch() + DepositFold::bytes_per_patch() + basic_method_per_patch;
}

}  // namespace metrolux
