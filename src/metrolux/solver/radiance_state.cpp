#include "metrolux/solver/radiance_state.h"

#include "metrolux/math/frame.h"

#include <algorithm>
#include <cmath>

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

Rgb RadianceState::glossy_weight(size_t s, bool indirect) const {
  const SideState& st = sides_[s];
  const Representative& rep = indirect ? st.rep_ind : st.rep;
  if (!rep.valid()) return Rgb{0};
  const uint32_t mat = world_->material_id(patch_of(s));
  const Brdfs& brdfs = world_->brdfs();
  const Material& m = brdfs.material(mat);
  if (!m.is_glossy()) return Rgb{0};
  const float cos_rep = dot(rep.w_world, side_normal(s));
  if (!(cos_rep > 0)) return Rgb{0};
  const float denom = std::abs(luminance(rep.E * brdfs.delta_a(mat, cos_rep)));
  if (!(denom > 0)) return Rgb{0};
  Rgb R = rep.E * ((indirect ? st.C_ind : st.C) / denom);
  // The cap: R ks g/pi <= Ld per channel (ks g = rho − kd, the lobe's directional albedo).
  const Rgb lobe_albedo = brdfs.rho(mat, cos_rep) - m.kd;
  const Rgb& Ld = indirect ? st.Ld_ind : st.Ld;
  for (int c = 0; c < 3; ++c) {
    const float limit = lobe_albedo[c] > 0 ? kPi * std::max(0.0f, Ld[c]) / lobe_albedo[c] : 0.0f;
    R[c] = std::clamp(R[c], 0.0f, limit);
    if (!std::isfinite(R[c])) R[c] = 0;
  }
  return R;
}

Rgb RadianceState::difference_term(size_t s, Vec3 wo_world, bool indirect) const {
  const SideState& st = sides_[s];
  const Representative& rep = indirect ? st.rep_ind : st.rep;
  const Rgb R = glossy_weight(s, indirect);
  if (is_black(R)) return Rgb{0};
  const Frame frame(side_normal(s));
  const Vec3 wi = frame.to_local(rep.w_world), wo = frame.to_local(wo_world);
  if (wi.z <= 0 || wo.z <= 0) return Rgb{0};
  return R * world_->brdfs().delta_f(world_->material_id(patch_of(s)), wi, wo);
}

Rgb RadianceState::reflected_radiance(size_t s, Vec3 wo_world, bool indirect) const {
  const Rgb L = (indirect ? sides_[s].Ld_ind : sides_[s].Ld) + difference_term(s, wo_world, indirect);
  return Rgb{std::max(0.0f, L.r), std::max(0.0f, L.g), std::max(0.0f, L.b)};
}

Rgb RadianceState::indirect_glossy_shape(size_t s, Vec3 wo_world) const {
  return shape(sides_[s].rep_ind, s, wo_world);
}

}  // namespace metrolux
