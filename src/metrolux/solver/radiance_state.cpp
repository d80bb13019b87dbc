#include "metrolux/solver/radiance_state.h"

#include "metrolux/math/frame.h"

namespace metrolux {

Rgb RadianceState::emitted(size_t s) const {
  const Material& m = world_->material(patch_of(s));
  return m.emits_from(is_front(s)) ? m.Le : Rgb{0};
}

void RadianceState::main_radiance_by_side(std::vector<Rgb>& front, std::vector<Rgb>& back) const {
  const size_t n = world_->patch_count();
  front.resize(n);
  back.resize(n);
  for (size_t p = 0; p < n; ++p) {
    front[p] = main_radiance(side_index(p, true));
    back[p] = main_radiance(side_index(p, false));
  }
}

Rgb RadianceState::power(size_t s) const {
  return main_radiance(s) * (kPi * world_->open_area_of(s));
}

// E_rep ⊙ Δf(w_rep, wo) / |Lum(E_rep ⊙ Δa(w_rep))|, both directions on side s's hemisphere.
Rgb RadianceState::shape(const Representative& rep, size_t s, Vec3 wo_world) const {
  if (!rep.valid()) return Rgb{0};
  uint32_t mat = world_->material_id(patch_of(s));
  const Brdfs& brdfs = world_->brdfs();
  if (!brdfs.material(mat).is_glossy()) return Rgb{0};
  Frame frame(side_normal(s));
  Vec3 wi = frame.to_local(rep.w_world), wo = frame.to_local(wo_world);
  if (wi.z <= 0 || wo.z <= 0) return Rgb{0};
  float denom = std::abs(luminance(rep.E * brdfs.delta_a(mat, wi.z)));
  if (!(denom > 0)) return Rgb{0};
  return rep.E * brdfs.delta_f(mat, wi, wo) / denom;
}

Rgb RadianceState::difference_term(size_t s, Vec3 wo_world, bool indirect) const {
  const SideState& st = sides_[s];
  return indirect ? shape(st.rep_ind, s, wo_world) * st.C_ind : shape(st.rep, s, wo_world) * st.C;
}

Rgb RadianceState::indirect_glossy_shape(size_t s, Vec3 wo_world) const {
  return shape(sides_[s].rep_ind, s, wo_world);
}

}  // namespace metrolux
