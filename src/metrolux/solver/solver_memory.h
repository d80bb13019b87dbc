#pragma once
// Bytes per patch of the solver's state before a solve, at most (what `metrolux info` and the
// memory check use): the radiance state (radiance_state.h: the slot index, the reached sides' Ld,
// the glossy sides' representatives), the fold's sums (deposit_fold.h), the mapping
// (basic_method.h) and a Metropolis iteration's receiver connection (connection.h), with every
// side reached. It depends on how many patches are glossy. After a solve,
// SolverStats::bytes_per_patch is the same sum from the containers as allocated (the sides the
// solve actually reached).
#include "metrolux/world/world.h"

#include <cstddef>

namespace metrolux {

// For `patches` patches of which `glossy_patches` have a glossy material.
double solver_bytes_per_patch(size_t patches, size_t glossy_patches);
// For the patches of `world`.
double solver_bytes_per_patch(const World& world);

}  // namespace metrolux
