#pragma once
// Bytes per patch of the solver's state before a solve (what `metrolux info` and the memory check
// use): the radiance state (radiance_state.h), the fold's sums (deposit_fold.h), the source
// densities and the two mappings (basic_method.h). After a solve, SolverStats::bytes_per_patch
// is the same sum from the containers as allocated.
#include <cstddef>

namespace metrolux {

size_t solver_bytes_per_patch();

}  // namespace metrolux
