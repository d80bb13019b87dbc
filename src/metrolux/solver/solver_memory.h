#pragma once
// Bytes per patch of the solver's state, what SolverStats::bytes_per_patch and the memory figure
// (world/memory_footprint.h) count: the radiance state (radiance_state.h), the fold's sums
// (deposit_fold.h) and the sampling structures of this and the last iteration's basic method
// (basic_method.h).
#include <cstddef>

namespace metrolux {

size_t solver_bytes_per_patch();

}  // namespace metrolux
