#pragma once
// Per-patch-side radiance representation of Metropolis iteration (paper §2.4, ALGORITHM.md §2).
//
// For every side s (side_index(patch, front)) it keeps
//   Ld      main part of the reflected radiance: average over steps of E ⊙ rho(wi) / pi
//   Ld_ind  the same, but only of irradiance whose source radiance was itself reflected light
//           (not emission): the indirect part the image pass adds to its per-pixel direct light
//   C       average over steps of Lum(E ⊙ Δa(wi))                 (and C_ind for indirect only)
//   rep     representative irradiance sample E_rep from direction w_rep (and rep_ind)
// so that the outgoing radiance toward w is
//   L_s(w) = Le_s + Ld_s + R_s ⊙ Δf_s(w_rep, w),   R_s = E_rep * C_s / Lum(E_rep ⊙ Δa_s(w_rep)).
#include "metrolux/solver/world.h"

#include <vector>

namespace metrolux {

struct Representative {
  Rgb E{0};          // irradiance sample (any scale: R is rescaled by C)
  Vec3 w_world{};    // unit direction toward where it came from, on the side's hemisphere
  float value = 0;   // |Lum(w * E ⊙ Δa(w_rep))| of the weighted deposit that set it (0: unset)
  bool valid() const { return value > 0; }
};

struct SideState {
  Rgb Ld{0}, Ld_ind{0};
  float C = 0, C_ind = 0;
  Representative rep, rep_ind;
};

class RadianceState {
 public:
  explicit RadianceState(const World& world) : world_(&world), sides_(2 * world.patch_count()) {}

  size_t side_count() const { return sides_.size(); }
  const SideState& side(size_t s) const { return sides_[s]; }
  SideState& side(size_t s) { return sides_[s]; }
  static size_t patch_of(size_t s) { return s / 2; }
  static bool is_front(size_t s) { return (s & 1) == 0; }

  // Emitted radiance of side s (Le of its material if it emits from that side, else 0).
  Rgb emitted(size_t s) const;
  // Direction-independent outgoing radiance Le + Ld of side s (what a bake stores).
  Rgb main_radiance(size_t s) const { return emitted(s) + sides_[s].Ld; }
  // Le + Ld of every patch's front and back side, one value per patch each (for per-vertex
  // smoothing and bakes).
  void main_radiance_by_side(std::vector<Rgb>& front, std::vector<Rgb>& back) const;
  // Power leaving side s of its main part: pi * A_open * (Le + Ld), A_open the side's open area
  // (World::open_area_of). The difference part carries none.
  Rgb power(size_t s) const;
  // Reflected radiance difference term R_s ⊙ Δf_s(w_rep, wo) toward world direction wo
  // (0 for diffuse materials, unset representatives, or wo on the other hemisphere).
  // indirect selects rep_ind/C_ind instead of rep/C.
  Rgb difference_term(size_t s, Vec3 wo_world, bool indirect) const;
  // The normalised shape E_rep ⊙ Δf(w_rep, wo) / Lum(E_rep ⊙ Δa(w_rep)) of the indirect
  // representative (ALGORITHM.md §6): the glossy eye term is C_ind times its average over steps.
  Rgb indirect_glossy_shape(size_t s, Vec3 wo_world) const;

  // Normal of side s (the patch's geometric normal, flipped for the back side).
  Vec3 side_normal(size_t s) const {
    Vec3 n = world_->patch(patch_of(s)).normal;
    return is_front(s) ? n : -n;
  }
  const World& world() const { return *world_; }

  // Bytes of solver state per patch (both sides), for stats.
  static constexpr size_t bytes_per_patch() { return 2 * sizeof(SideState); }

 private:
  Rgb shape(const Representative& rep, size_t s, Vec3 wo_world) const;
  const World* world_;
  std::vector<SideState> sides_;
};

}  // namespace metrolux
