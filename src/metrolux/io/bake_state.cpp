// make_bake_mesh from a solver state (separate from bake.cpp so that the mesh-only parts link
// without the solver).
#include "metrolux/io/bake.h"
#include "metrolux/solver/radiance_state.h"

namespace metrolux {

BakeMesh make_bake_mesh(const RadianceState& state, const BakeOptions& options) {
  std::vector<Rgb> front, back;
  state.main_radiance_by_side(front, back);
  const World& world = state.world();
  return make_bake_mesh(world.mesh(), front, back, options, world.open_areas(true), world.open_areas(false));
}

}  // namespace metrolux
