// make_bake_mesh from a solver state (separate from bake.cpp so that the mesh-only parts link
// without the solver).
#include "metrolux/io/bake.h"
#include "metrolux/solver/radiance_state.h"

namespace metrolux {

BakeMesh make_bake_mesh(const RadianceState& state, const BakeOptions& options) {
  const World& world = state.world();
  const size_t n = world.patch_count();
  std::vector<Rgb> front(n), back(n);
  for (size_t p = 0; p < n; ++p) {
    front[p] = state.main_radiance(side_index(p, true));
    back[p] = state.main_radiance(side_index(p, false));
  }
  return make_bake_mesh(world.mesh(), front, back, options);
}

}  // namespace metrolux
