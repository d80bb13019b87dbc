#include "metrolux/solver/radiance_state.h"

#include "metrolux/math/frame.h"
#include "metrolux/util/check.h"

#include <algorithm>
#include <cmath>

namespace metrolux {

const GlossySide RadianceState::kNoGlossy{};

RadianceState::RadianceState(const World& world)
    : world_(&world),
      slot_of_(2 * world.patch_count(), kNoSlot),
      absolute_(2 * world.patch_count()),
      scaled_(2 * world.patch_count()),
      values_(2 * world.patch_count()),
      slot_info_(2 * world.patch_count()),
      touched_((2 * world.patch_count() + 63) / 64, 0) {
  CHECK_MSG(slot_of_.size() < kNoSlot, "{} patch sides: more than the slot index holds", slot_of_.size());
  const size_t n = world.patch_count(), words = (n + 63) / 64;
  glossy_bits_.assign(words, 0);
  glossy_rank_.assign(words, 0);
  size_t glossy_patches = 0;
  for (size_t p = 0; p < n; ++p)
    if (world.material(p).is_glossy()) glossy_bits_[p / 64] |= uint64_t{1} << (p % 64);
  for (size_t w = 0; w < words; ++w) {
    CHECK_MSG(glossy_patches <= UINT32_MAX, "{} glossy patches: more than the index holds", glossy_patches);
    glossy_rank_[w] = static_cast<uint32_t>(glossy_patches);
    glossy_patches += static_cast<size_t>(bit_count(glossy_bits_[w]));
  }
  glossy_.resize(2 * glossy_patches);
}

GlossySide& RadianceState::glossy(size_t s) {
  CHECK_MSG(has_glossy(s), "side {} is not on a glossy patch", s);
  return glossy_[glossy_index(s)];
}

uint32_t RadianceState::add_slot(size_t s) {
  SlotInfo info;
  info.side = static_cast<uint32_t>(s);
  info.area = world_->patch(patch_of(s)).area;
  info.open_area = world_->open_area_of(s);
  info.glossy = has_glossy(s);
  info.emits = !is_black(emitted(s));
  if (packed_) unpack();
  if (info.glossy) glossy_slot_sides_.push_back(static_cast<uint32_t>(s));
  const auto k = static_cast<uint32_t>(slot_info_.push_back(info));
  absolute_.grow_to(k + 1);
  slot_of_[s] = k;
  return k;
}

void RadianceState::sort_slots() {
  if (packed_) unpack();
  std::vector<uint32_t> order;
  order.reserve(slot_info_.size());
  for (uint32_t& k : slot_of_)
    if (k != kNoSlot) {
      const auto j = static_cast<uint32_t>(order.size());
      order.push_back(k);
      k = j;
    }
  slot_info_.permute(order);
  absolute_.permute(order);
  if (!scaled_.empty()) {
    scaled_.grow_to(absolute_.size());
    scaled_.permute(order);
  }
}

void RadianceState::set_side(size_t s, const SideState& v) {
  if (slot_of_[s] == kNoSlot && is_black(v.Ld) && is_black(v.Ld_ind)) return;
  if (packed_) unpack();
  const uint32_t k = slot(s);
  const double n = 1.0 / inv_n_;
  SideSums& a = absolute_[k];
  a = SideSums{};
  a.main += v.Ld;
  a.main_ind += v.Ld_ind;
  a.main *= n;
  a.main_ind *= n;
  if (k < scaled_.size()) scaled_[k] = SideSums{};
}

void RadianceState::set_C(size_t s, float C, float C_ind) {
  GlossySide& g = glossy(s);
  const double n = 1.0 / inv_n_;
  g.c = g.c_ind = 0;
  g.c_abs = C * n;
  g.c_ind_abs = C_ind * n;
}

std::array<double, 2> RadianceState::luminance_sums(size_t s) const {
  const uint32_t k = slot_of_[s];
  return k == kNoSlot ? std::array<double, 2>{0, 0} : slot_luminance_sums(k);
}

std::array<double, 2> RadianceState::area_luminance_sums(size_t s) const {
  const uint32_t k = slot_of_[s];
  if (k == kNoSlot) return {0, 0};
  const double area = slot_info_[k].area;
  const std::array<double, 2> l = luminance_sums(s);
  return {area * l[0], area * l[1]};
}

void RadianceState::record_change(size_t s) {
  touched_[s / 64] |= uint64_t{1} << (s % 64);
  const uint32_t k = slot_of_[s];
  const SlotInfo& info = slot_info_[k];
  SideChange& c = changes_.emplace_back();
  c.side = static_cast<uint32_t>(s);
  c.area = info.area;
  c.open_area = info.open_area;
  c.emits = info.emits;
  c.glossy = info.glossy;
  const std::array<double, 2> l = slot_luminance_sums(k);
  c.old_area_luminance = info.area * (b_ * l[0] + l[1]) * inv_n_;
  totals_[0] -= info.area * l[0];
  totals_[1] -= info.area * l[1];
}

void RadianceState::begin_epoch(bool reset) {
  if (packed_) unpack();
  ++epoch_;
  const bool do_reset = reset || reset_next_;
  reset_next_ = false;
  std::vector<SideChange> previous;
  previous.swap(changes_);
  changes_.reserve(previous.capacity());
  for (const SideChange& c : previous) touched_[c.side / 64] &= ~(uint64_t{1} << (c.side % 64));
  if (!do_reset) return;
  // The previous epoch's sides are the ones with non-zero sums (burn-in: each epoch starts
  // afresh): zeroed, and changed in this one.
  const auto zero = [](const SideSums& x) {
    return x.main.r == 0 && x.main.g == 0 && x.main.b == 0 && x.main_ind.r == 0 && x.main_ind.g == 0 &&
           x.main_ind.b == 0;
  };
  for (const SideChange& c : previous) {
    const size_t s = c.side;
    const uint32_t k = slot_of_[s];
    if (k == kNoSlot) continue;
    // Already zero (reset before and not reached since): no change.
    GlossySide* g = has_glossy(s) ? &glossy_[glossy_index(s)] : nullptr;
    if (zero(absolute_[k]) && (k >= scaled_.size() || zero(scaled_[k])) &&
        (!g || (g->c == 0 && g->c_ind == 0 && g->c_abs == 0 && g->c_ind_abs == 0)))
      continue;
    record_change(s);
    absolute_[k] = SideSums{};
    if (k < scaled_.size()) scaled_[k] = SideSums{};
    if (g) g->c = g->c_ind = g->c_abs = g->c_ind_abs = 0;
  }
}

void RadianceState::touch_all_for_reset() {
  totals_ = {0, 0};
  for (size_t k = 0; k < slot_info_.size(); ++k) {
    const std::array<double, 2> l = area_luminance_sums(slot_info_[k].side);
    totals_[0] += l[0];
    totals_[1] += l[1];
  }
  for (size_t k = 0; k < slot_info_.size(); ++k) touch(slot_info_[k].side);
  end_changes();
  reset_next_ = true;
}

void RadianceState::end_changes() {
  // The changed sides' sums are read in the order they were touched, i.e. at random: their slot
  // indices and then their sums are prefetched ahead (no effect on any result).
  constexpr size_t kAhead = 8;
  const size_t n = changes_.size();
  for (size_t i = 0; i < n; ++i) {
    if (i + 2 * kAhead < n) prefetch_slot_index(changes_[i + 2 * kAhead].side);
    if (i + kAhead < n) prefetch_side(changes_[i + kAhead].side);
    SideChange& c = changes_[i];
    const std::array<double, 2> l = slot_luminance_sums(slot_of_[c.side]);
    c.lum[0] = l[0];
    c.lum[1] = l[1];
    totals_[0] += c.area * l[0];
    totals_[1] += c.area * l[1];
  }
}

void RadianceState::materialize() {
  if (!packed_) {
    values_.clear();
    for (size_t k = 0; k < slot_info_.size(); ++k) values_.push_back(slot_value(k));
    absolute_.clear();
    scaled_.clear();
    packed_ = true;
  }
  for (uint32_t s : glossy_slot_sides_) {
    const float C0 = C(s, false), C1 = C(s, true);
    GlossySide& g = glossy_[glossy_index(s)];
    g.c = g.c_ind = 0;
    g.c_abs = C0;
    g.c_ind_abs = C1;
  }
  b_ = 0;
  inv_n_ = 1;
  for (const SideChange& c : changes_) touched_[c.side / 64] &= ~(uint64_t{1} << (c.side % 64));
  std::vector<SideChange>().swap(changes_);
  reset_next_ = false;
  ++epoch_;
  totals_ = {0, 0};
  for (size_t k = 0; k < slot_info_.size(); ++k) totals_[1] += area_luminance_sums(slot_info_[k].side)[1];
}

void RadianceState::unpack() {
  absolute_.clear();
  for (size_t k = 0; k < values_.size(); ++k) {
    SideSums a{};
    a.main += values_[k].Ld;
    a.main_ind += values_[k].Ld_ind;
    absolute_.push_back(a);
  }
  values_.clear();
  packed_ = false;
}

double RadianceState::bytes_per_patch(size_t patches, size_t glossy_patches, double reached_sides_per_patch,
                                      bool scaled) {
  if (patches == 0) return 0.0;
  const double words = static_cast<double>((patches + 63) / 64);
  const double per_slot = sizeof(SlotInfo) + sizeof(SideSums) * (scaled ? 2.0 : 1.0);
  const double bytes = 2.0 * static_cast<double>(patches) * (sizeof(uint32_t) + 1.0 / 8.0) +
                       reached_sides_per_patch * static_cast<double>(patches) * per_slot +
                       2.0 * static_cast<double>(glossy_patches) * sizeof(GlossySide) +
                       words * (sizeof(uint64_t) + sizeof(uint32_t));
  return bytes / static_cast<double>(patches);
}

double RadianceState::bytes_per_patch() const {
  const size_t patches = world_->patch_count();
  if (patches == 0) return 0.0;
  const double bytes =
      static_cast<double>(slot_of_.capacity() * sizeof(uint32_t) + absolute_.capacity_bytes() +
                          scaled_.capacity_bytes() + values_.capacity_bytes() + slot_info_.capacity_bytes() +
                          glossy_.capacity() * sizeof(GlossySide) + glossy_bits_.capacity() * sizeof(uint64_t) +
                          glossy_rank_.capacity() * sizeof(uint32_t) + touched_.capacity() * sizeof(uint64_t) +
                          glossy_slot_sides_.capacity() * sizeof(uint32_t) + changes_.capacity() * sizeof(SideChange));
  return bytes / static_cast<double>(patches);
}

Rgb RadianceState::emitted(size_t s) const { return world_->emission(patch_of(s), is_front(s)); }

void RadianceState::main_radiance_by_side(std::vector<Rgb>& front, std::vector<Rgb>& back) const {
  const size_t n = world_->patch_count();
  front.resize(n);
  back.resize(n);
  for (size_t p = 0; p < n; ++p) {
    front[p] = main_radiance(side_index(p, true));
    back[p] = main_radiance(side_index(p, false));
  }
}

Rgb RadianceState::power(size_t s) const { return main_radiance(s) * (kPi * world_->open_area_of(s)); }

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
  const GlossySide& gs = glossy(s);
  const Representative& rep = indirect ? gs.rep_ind : gs.rep;
  if (!rep.valid()) return Rgb{0};
  const SideState st = side(s);
  const uint32_t mat = world_->material_id(patch_of(s));
  const Brdfs& brdfs = world_->brdfs();
  const Material& m = brdfs.material(mat);
  if (!m.is_glossy()) return Rgb{0};
  const float cos_rep = dot(rep.w_world, side_normal(s));
  if (!(cos_rep > 0)) return Rgb{0};
  const float denom = std::abs(luminance(rep.E * brdfs.delta_a(mat, cos_rep)));
  if (!(denom > 0)) return Rgb{0};
  Rgb R = rep.E * (C(s, indirect) / denom);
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

namespace {
Rgb nonnegative(Rgb L) { return Rgb{std::max(0.0f, L.r), std::max(0.0f, L.g), std::max(0.0f, L.b)}; }
}  // namespace

Rgb RadianceState::difference_with(Rgb R, uint32_t mat, const Frame& frame, Vec3 w_rep_world, Vec3 wo_world) const {
  if (is_black(R)) return Rgb{0};
  const Vec3 wi = frame.to_local(w_rep_world), wo = frame.to_local(wo_world);
  if (wi.z <= 0 || wo.z <= 0) return Rgb{0};
  return R * world_->brdfs().delta_f(mat, wi, wo);
}

Rgb RadianceState::difference_term(size_t s, Vec3 wo_world, bool indirect) const {
  const GlossySide& gs = glossy(s);
  const Representative& rep = indirect ? gs.rep_ind : gs.rep;
  const Rgb R = glossy_weight(s, indirect);
  if (is_black(R)) return Rgb{0};  // before the frame: most sides have no difference term
  return difference_with(R, world_->material_id(patch_of(s)), Frame(side_normal(s)), rep.w_world, wo_world);
}

Rgb RadianceState::reflected_radiance(size_t s, Vec3 wo_world, bool indirect) const {
  const SideState st = side(s);
  return nonnegative((indirect ? st.Ld_ind : st.Ld) + difference_term(s, wo_world, indirect));
}

Rgb RadianceState::reflected_radiance_with(Rgb Ld, Rgb R, uint32_t mat, const Frame& frame, Vec3 w_rep_world,
                                           Vec3 wo_world) const {
  return nonnegative(Ld + difference_with(R, mat, frame, w_rep_world, wo_world));
}

Rgb RadianceState::indirect_glossy_shape(size_t s, Vec3 wo_world) const {
  return shape(glossy(s).rep_ind, s, wo_world);
}

}  // namespace metrolux
