// make_bake_mesh from a solver state (separate from bake.cpp so that the mesh-only parts link
// without the solver).
#include "metrolux/io/bake.h"
#include "metrolux/solver/radiance_state.h"

namespace metrolux {

BakeMesh make_bake_mesh(const RadianceState& state, const BakeOptions& options) {
  std::vector<Rgb> front, back;
  state.main_radiance_by_side(front, back);
  const World& world = state.world();
  BakeOptions o = options;
  const auto& sky = world.scene().unsplit_materials;
  o.exclude_materials.insert(o.exclude_materials.end(), sky.begin(), sky.end());
  o.textures = &world.scene().textures;
  if (world.textures().textured()) {
    const auto& materials = world.scene().materials;
    o.reflectance.resize(world.mesh().triangle_count());
    for (size_t p = 0; p < o.reflectance.size(); ++p) {
      const Material& m = materials[world.mesh().material_ids[p]];
      const AlbedoTint t = world.textures().patch_tint(uint32_t(p));
      o.reflectance[p] = m.kd * t.kd + m.ks * t.ks;
    }
  }
  if (world.textures().emission_textured()) {
    o.emission_tint.resize(world.mesh().triangle_count());
    for (size_t p = 0; p < o.emission_tint.size(); ++p)
      o.emission_tint[p] = world.textures().patch_emission_tint(uint32_t(p));
  }
  return make_bake_mesh(world.mesh(), world.scene().materials, front, back, o, world.open_areas(true),
                        world.open_areas(false));
}

}  // namespace metrolux
