#include "metrolux/solver/solver_memory.h"

#include "metrolux/solver/deposit_fold.h"
#include "metrolux/solver/radiance_state.h"

namespace metrolux {

size_t solver_bytes_per_patch() {
  // BasicMethod per side: the CDF's double and the lobe probability's float; two of them live
  // at once (this iteration's and the previous one, solver.cpp).
  constexpr size_t basic_method_per_patch = 2 * 2 * (sizeof(double) + sizeof(float));
  return RadianceState::bytes_per_patch() + DepositFold::bytes_per_patch() + basic_method_per_patch;
}

}  // namespace metrolux
