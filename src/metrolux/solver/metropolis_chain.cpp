// Proposals of the Metropolis chain (docs/DESIGN.md §6.1).
#include "metrolux/solver/metropolis_chain.h"

#include <cmath>

namespace metrolux {

UnitPoint uniform_point(Rng& rng) {
  return {rng.uniform_double(), rng.uniform_double(), rng.uniform_double(), rng.uniform_double()};
}

UnitPoint perturb(const UnitPoint& u, double size, Rng& rng) {
  UnitPoint v;
  for (int i = 0; i < 4; ++i) {
    double x = u[i] + (rng.uniform_double() - 0.5) * size;
    x -= std::floor(x);
    v[i] = x < 1.0 ? x : 0.0;
  }
  return v;
}

UnitPoint perturb_in_interval(const UnitPoint& u, double lo, double width, double size, Rng& rng) {
  UnitPoint v;
  for (int i = 0; i < 4; ++i) {
    double x = (i == 0 ? (u[0] - lo) / width : u[i]) + (rng.uniform_double() - 0.5) * size;
    x -= std::floor(x);
    if (!(x < 1.0)) x = 0.0;
    v[i] = i == 0 ? std::min(lo + width * x, std::nextafter(lo + width, lo)) : x;
  }
  return v;
}

}  // namespace metrolux
