#include "metrolux/solver/solver_memory.h"

#include "metrolux/solver/deposit_fold.h"
#include "metrolux/solver/radiance_state.h"

namespace metrolux {

double solver_bytes_per_patch(size_t patches, size_t glossy_patches) {
  // Per side, a double and a float (the power and the lobe probability) in the source densities
  // and in each of the two mappings that live at once (this iteration's and the previous one's,
  // solver.cpp; their CDF guide tables add a fraction of a byte); the float only in a world with
  // a glossy patch (SourceDensities). The solve's own stats report the figure from the allocated
  // containers (SolverStats::bytes_per_patch).
  const double basic_method_per_patch = 3.0 * 2.0 * (sizeof(double) + (glossy_patches > 0 ? sizeof(float) : 0));
  // A Metropolis iteration's receiver connection (connection.h): a CDF entry per side and the
  // patch's area.
  const double connection_per_patch = 2.0 * sizeof(double) + sizeof(float);
  return RadianceState::bytes_per_patch(patches, glossy_patches) + DepositFold::bytes_per_patch(patches, glossy_patches) +
         basic_method_per_patch + connection_per_patch;
}

double solver_bytes_per_patch(const World& world) {
  size_t glossy = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) glossy += world.material(p).is_glossy() ? 1 : 0;
  return solver_bytes_per_patch(world.patch_count(), glossy);
}

}  // namespace metrolux
