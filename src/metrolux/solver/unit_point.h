#pragma once
// A point u = (u1, u2, u3, u4) of the unit cube U = [0,1)^4: the random numbers that drive one
// transfer through the basic method (docs/DESIGN.md §4) and the state of a Metropolis chain
// (docs/DESIGN.md §6). Every coordinate is in [0, 1).
#include <array>

namespace metrolux {

using UnitPoint = std::array<double, 4>;

}  // namespace metrolux
