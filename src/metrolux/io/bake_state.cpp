// make_bake_mesh from a solver state (separate from bake.cpp so that the mesh-only parts link
// without the solver).
#include "metrolux/io/bake.h"
#include "metrolux/solver/radiance_state.h"

namespace metrolux {

BakeMesh make_bake_mesh(const RadianceState& state, const BakeOptions& options) {
  std::vector<Rgb> front, back;
  state.main_radiance_by_side(front, back);
  return make_bake_mesh(state.world().mesh(), state.world().scene().materials, front, back, options);
}

}  // namespace metrolux
