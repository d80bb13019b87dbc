// make_bake_mesh from a solver state (separate from bake.cpp so that the mesh-only parts link
// without the solver).
#include "metrolux/io/bake.h"
#include "metrolux/solver/radiance_state.h"

namespace metrolux {

BakeMesh make_bake_mesh(const RadianceState& state, const BakeOptions& options) {
  std::vector<Rgb> front, back;
  state.main_radiance_by_side(front, back);
  BakeOptions o = options;
  const auto& sky = state.world().scene().unsplit_materials;
  o.exclude_materials.insert(o.exclude_materials.end(), sky.begin(), sky.end());
  return make_bake_mesh(state.world().mesh(), state.world().scene().materials, front, back, o);
}

}  // namespace metrolux
