#include "metrolux/solver/solver_memory.h"

#include "metrolux/solver/basic_method.h"
#include "metrolux/solver/radiance_state.h"

#include <algorithm>

namespace metrolux {

double solver_bytes_per_patch(size_t patches, size_t glossy_patches) {
  // At most: every side reached (a slot and both kinds of sums, radiance_state.h). A closed
  // interior reaches about one side per patch, so a solve's own figure
  // (SolverStats::bytes_per_patch, from the allocated containers) is usually well below.
  constexpr double kReached = 2.0;
  // The mapping (basic_method.h) and a Metropolis iteration's receiver connection
  // (connection.h): a WeightDistribution each over the sides, in the larger of its two forms
  // (flat: a CDF entry per side and the guide table, at most half an entry per side; tree: three
  // 16-bit columns per side, three double sums per group of kGroup sides and per block of
  // kBlockItems, and the blocks' CDF), the lobe probability of each glossy side and the
  // connection's patch areas.
  using Tree = SourceDistribution::Tree;
  const double flat_per_side = sizeof(double) + 0.5 * sizeof(uint32_t);
  const double tree_per_side =
      3 * sizeof(uint16_t) + 3 * sizeof(double) / static_cast<double>(Tree::kGroup) +
      (3 * sizeof(double) + sizeof(double) + sizeof(uint32_t)) / static_cast<double>(Tree::kBlockItems);
  const double cdf_per_patch = 2.0 * std::max(flat_per_side, tree_per_side);
  const double mapping_per_patch = cdf_per_patch + 2.0 * sizeof(float) * static_cast<double>(glossy_patches) /
                                                       static_cast<double>(patches > 0 ? patches : 1);
  const double connection_per_patch = cdf_per_patch + sizeof(float);
  return RadianceState::bytes_per_patch(patches, glossy_patches, kReached) + mapping_per_patch + connection_per_patch;
}

double solver_bytes_per_patch(const World& world) {
  size_t glossy = 0;
  for (size_t p = 0; p < world.patch_count(); ++p) glossy += world.material(p).is_glossy() ? 1 : 0;
  return solver_bytes_per_patch(world.patch_count(), glossy);
}

}  // namespace metrolux
