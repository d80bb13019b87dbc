#pragma once
// Per-patch-side radiance representation of Metropolis iteration (paper §2.4, docs/DESIGN.md §3).
//
// For every side s (side_index(patch, front)) it keeps
//   Ld      main part of the reflected radiance: average over steps of E ⊙ rho(wi) / pi
//   Ld_ind  the same, but only of irradiance whose source radiance was itself reflected light
//           (not emission): the indirect part the image pass adds to its per-pixel direct light
//   C       average over steps of Lum(E ⊙ Δa(wi))                 (and C_ind for indirect only)
//   rep     representative irradiance sample E_rep from direction w_rep (and rep_ind)
// so that the outgoing radiance toward w is
//   L_s(w) = Le_s + Ld_s + R_s ⊙ Δf_s(w_rep, w),   R_s = E_rep * C_s / Lum(E_rep ⊙ Δa_s(w_rep)).
// Ld, Ld_ind, C and C_ind are not stored: they are read from the sums of the side's deposits
// with the global factors applied at read time (docs/DESIGN.md §7.3, the lazy update),
//   Ld = (b · S_scaled + S_absolute) / n,
// S_scaled the per-unit-b sums (a Metropolis solve's chain deposits), S_absolute the absolute
// ones (shooting's, the independent steps' own MIS part), b = b̄ and n the step count the
// solver set last (set_factors). A state outside a solve reads its values with b = 0, n = 1 (a
// value set with set_side is its absolute sum). So an iteration changes only the sums of the
// sides it touched; the log of which sides those were (changes, by epoch) lets the
// distributions built on the state follow in O(touched) (basic_method.h, connection.h).
// The sums are kept only for the sides that have been given a value: a side has a *slot* once
// light has reached it (the deposit fold appends slots in chain order, so their order is
// deterministic) or once a value was set; every other side reads as zero. A side costs its 4-byte
// slot index, and a reached side its slot (a closed interior reaches about one side of each
// patch; the back sides of its walls never). The C sums and the representatives are kept only for
// the sides of glossy patches (GlossySide, through a dense index built once from the world's
// materials): a diffuse side's C is always 0 and its representatives are never offered anything,
// so a diffuse scene pays nothing for them.
#include "metrolux/math/frame.h"
#include "metrolux/util/bit_count.h"
#include "metrolux/util/chunked_vector.h"
#include "metrolux/world/world.h"

#include <array>
#include <cstdint>
#include <vector>

namespace metrolux {

struct Representative {
  Rgb E{0};         // irradiance sample (any scale: R is rescaled by C)
  Vec3 w_world{};   // unit direction toward where it came from, on the side's hemisphere
  float value = 0;  // |Lum(w * E ⊙ Δa(w_rep))| of the weighted deposit that set it (0: unset)
  bool valid() const { return value > 0; }
};

// A side's main part (a value read from the sums, or one to set).
struct SideState {
  Rgb Ld{0}, Ld_ind{0};
};

// A slot's deposit sums of E ⊙ rho / pi (main) and of E_ind ⊙ rho / pi (main_ind), weighted.
struct SideSums {
  Rgbd main, main_ind;
};

// What the per-iteration passes over the slots need of a slot's side, kept with the slot so
// that they read it in slot order instead of looking it up in the world's per-side tables.
struct SlotInfo {
  uint32_t side = 0;
  float area = 0;       // the patch's area
  float open_area = 0;  // World::open_area_of(side)
  bool glossy = false;  // has_glossy(side)
  bool emits = false;   // emitted(side) is not black
};

// One entry of the change log (RadianceState::changes): a side whose sums changed in this epoch,
// with what the passes over the changed sides need of it, so that they read the log in order
// instead of the side's slot and the world's tables at random.
struct SideChange {
  uint32_t side = 0;
  float area = 0, open_area = 0;  // the patch's area and the side's open area (SlotInfo)
  bool emits = false, glossy = false;
  double old_area_luminance = 0;  // A Lum(Ld) when first touched, under the factors of then
  double lum[2] = {0, 0};         // Lum(S_scaled), Lum(S_absolute) as of end_changes
};

// The glossy-only part of a side's state (sides of glossy patches only): the sums C is read from,
// C = (b · c + c_abs) / n (RadianceState::C), and the representatives.
struct GlossySide {
  double c = 0, c_ind = 0;          // per unit b: sums of |Lum(E ⊙ Δa)| (and of E_ind) times the weights
  double c_abs = 0, c_ind_abs = 0;  // absolute
  Representative rep, rep_ind;
};

class RadianceState {
 public:
  explicit RadianceState(const World& world);

  static constexpr uint32_t kNoSlot = UINT32_MAX;

  size_t side_count() const { return slot_of_.size(); }
  // Ld and Ld_ind of side s (zero for a side without a slot), read from its sums.
  // (A const value: an assignment to it, which would change nothing, does not compile.)
  const SideState side(size_t s) const {
    const uint32_t k = slot_of_[s];
    return k == kNoSlot ? SideState{} : slot_value(k);
  }
  // Sets side s's value (its sums become v with n as it is, its per-unit-b sums 0); a side
  // without a slot gets one only for a non-zero value. Exact outside a solve (n = 1).
  void set_side(size_t s, const SideState& v);
  // C (indirect: C_ind) of side s, read from its sums; 0 for a side of a diffuse patch.
  float C(size_t s, bool indirect) const {
    if (!has_glossy(s)) return 0.0f;
    const GlossySide& g = glossy_[glossy_index(s)];
    return indirect ? static_cast<float>((g.c_ind * b_ + g.c_ind_abs) * inv_n_)
                    : static_cast<float>((g.c * b_ + g.c_abs) * inv_n_);
  }
  // Sets C and C_ind of side s (a side of a glossy patch): as set_side.
  void set_C(size_t s, float C, float C_ind);
  // Starts loading side s's slot index (a prefetch), for a prefetch_side a little later.
  void prefetch_slot_index(size_t s) const { __builtin_prefetch(&slot_of_[s]); }
  // Starts loading what side(s) reads (a prefetch, except for the slot index itself).
  void prefetch_side(size_t s) const {
    const uint32_t k = slot_of_[s];
    if (k == kNoSlot) return;
    if (packed_) return __builtin_prefetch(&values_[k]);
    __builtin_prefetch(&absolute_[k]);
    if (k < scaled_.size()) __builtin_prefetch(&scaled_[k]);
  }

  // The slots: sides that have (or had) a value, in the order they got it.
  size_t slot_count() const { return slot_info_.size(); }
  // The slots whose side is a side of a glossy patch (has_glossy).
  size_t glossy_slot_count() const { return glossy_slot_sides_.size(); }
  // Side s's slot, or kNoSlot.
  uint32_t slot_of(size_t s) const { return slot_of_[s]; }
  // Side s's slot, appended if it has none.
  uint32_t slot(size_t s) {
    const uint32_t k = slot_of_[s];
    return k != kNoSlot ? k : add_slot(s);
  }
  // Renumbers the slots in side order (the sums of nearby sides are then near each other).
  // Deterministic: it depends on which sides have slots only.
  void sort_slots();
  size_t side_of_slot(size_t k) const { return slot_info_[k].side; }
  const SlotInfo& slot_info(size_t k) const { return slot_info_[k]; }
  // Slot k's Ld and Ld_ind, read from its sums.
  const SideState slot_value(size_t k) const {
    if (packed_) return values_[k];
    Rgbd m{}, mi{};
    if (k < scaled_.size()) {
      m = scaled_[k].main;
      mi = scaled_[k].main_ind;
      m *= b_;
      mi *= b_;
    }
    m += absolute_[k].main;
    mi += absolute_[k].main_ind;
    return {m.to_rgb(inv_n_), mi.to_rgb(inv_n_)};
  }
  // The sides of the glossy slots, in the order they got their slot.
  const std::vector<uint32_t>& glossy_slot_sides() const { return glossy_slot_sides_; }

  // --- The sums and their factors, for the deposit fold (deposit_fold.h) ---
  // Slot k's absolute sums.
  SideSums& absolute_sums(size_t k) {
    if (packed_) unpack();
    return absolute_[k];
  }
  // Slot k's per-unit-b sums; the first call makes them for every slot (a Metropolis solve).
  SideSums& scaled_sums(size_t k) {
    if (packed_) unpack();
    if (scaled_.size() < absolute_.size()) scaled_.grow_to(absolute_.size());
    return scaled_[k];
  }
  bool has_scaled_sums() const { return !scaled_.empty(); }
  // The factors the sums are read with: b (per-unit-b sums) and 1/n.
  void set_factors(double b, double inv_n) {
    if (packed_) unpack();
    b_ = b;
    inv_n_ = inv_n;
  }
  double factor_b() const { return b_; }
  double factor_inv_n() const { return inv_n_; }
  // Lum of side s's sums (Lum(S_scaled), Lum(S_absolute)), in double; Lum(Ld) is b times the
  // first plus the second, over n (up to Ld's rounding to float). 0 for a side without a slot.
  std::array<double, 2> luminance_sums(size_t s) const;
  // The same times the patch's area (A Lum(Ld) = (b first + second) / n).
  std::array<double, 2> area_luminance_sums(size_t s) const;

  // The change log: a new epoch starts (the sides changed in the last one are forgotten, or with
  // `reset` their sums are set to 0 and they are the first changed sides of the new one: a
  // burn-in iteration's estimate replaced by the next, docs/DESIGN.md §7.3). Then touch() every
  // side before its sums change. Not safe concurrently with anything else on this state.
  void begin_epoch(bool reset);
  // Marks side s (with a slot) as changed in this epoch; the first time, its A Lum(Ld) under the
  // factors as they are is remembered (SideChange::old_area_luminance).
  void touch(size_t s) {
    if (!(touched_[s / 64] >> (s % 64) & 1)) record_change(s);
  }
  // Every side with a slot marked as changed, with its sums reset at the next begin_epoch
  // (solve()'s start: a carried-over state is replaced by the first estimate).
  void touch_all_for_reset();
  uint64_t epoch() const { return epoch_; }
  // The sides changed in this epoch, each once, in the order they were touched (their lum as of
  // the last end_changes).
  const std::vector<SideChange>& changes() const { return changes_; }
  // Sums of area_luminance_sums over every slot, kept as the sums change (begin_epoch's resets,
  // and end_changes after the touched sides' sums were added to).
  const std::array<double, 2>& total_area_luminance() const { return totals_; }
  // After the touched sides' sums have changed: brings total_area_luminance and the log's lum up
  // to date.
  void end_changes();
  // Sets every slot's value to what it reads under the factors and the factors to b = 0, n = 1,
  // so that the state reads the same and can be copied, set or solved again from there (solve()'s
  // end; O(slots)). The values are kept *packed*, as floats (SideState, 24 bytes a slot instead of
  // the 48 of the double sums: what a render holds through its image pass), and the double sums
  // and the change log's storage are freed; anything that changes sums or factors first unpacks
  // them into the absolute sums (the same values, exactly).
  void materialize();
  // Whether side s's patch is glossy (has a GlossySide).
  bool has_glossy(size_t s) const { return (glossy_bits_[patch_of(s) / 64] >> (patch_of(s) % 64)) & 1; }
  // The glossy part of side s: its own for a glossy patch, else a shared all-zero GlossySide
  // (C sums 0, representatives unset: what a diffuse side always has).
  const GlossySide& glossy(size_t s) const { return has_glossy(s) ? glossy_[glossy_index(s)] : kNoGlossy; }
  // The glossy part of side s to write; s must be a side of a glossy patch (has_glossy).
  GlossySide& glossy(size_t s);
  // The glossy part of the side with this glossy_index.
  GlossySide& glossy_by_index(size_t g) { return glossy_[g]; }
  const GlossySide& glossy_by_index(size_t g) const { return glossy_[g]; }
  // Number of sides with a GlossySide (2 per glossy patch).
  size_t glossy_side_count() const { return glossy_.size(); }
  // Dense index of side s among the glossy sides, 2 * (glossy patches before s's) + back; s must
  // be a side of a glossy patch.
  size_t glossy_index(size_t s) const {
    const size_t p = patch_of(s), word = p / 64;
    const uint64_t below = glossy_bits_[word] & ((uint64_t{1} << (p % 64)) - 1);
    return 2 * (glossy_rank_[word] + static_cast<size_t>(bit_count(below))) + (s & 1);
  }
  static size_t patch_of(size_t s) { return s / 2; }
  static bool is_front(size_t s) { return (s & 1) == 0; }

  // Emitted radiance of side s (World::emission: Le of its material if it emits from that side,
  // else 0; for the sky enclosure, the radiance its power is weighed by, docs/DESIGN.md §2.6).
  Rgb emitted(size_t s) const;
  // Direction-independent outgoing radiance Le + Ld of side s (what a bake stores).
  Rgb main_radiance(size_t s) const { return emitted(s) + side(s).Ld; }
  // Le + Ld of every patch's front and back side, one value per patch each (for per-vertex
  // smoothing and bakes).
  void main_radiance_by_side(std::vector<Rgb>& front, std::vector<Rgb>& back) const;
  // Power leaving side s of its main part: pi * A_open * (Le + Ld), A_open the side's open area
  // (World::open_area_of). The difference part carries none.
  Rgb power(size_t s) const;
  // The representative's weight R_s = E_rep * C_s / |Lum(E_rep ⊙ Δa_s(w_rep))|, capped per
  // channel at pi Ld_s / (ks g_n(cos_rep)) so that the cosine part of the outgoing radiance,
  // Ld_s − R_s ⊙ ks g_n(cos_rep)/pi, is never negative (docs/DESIGN.md §3). Since
  // Δf >= −ks g_n/pi, this makes Le_s + Ld_s + R_s ⊙ Δf_s(w_rep, w) >= 0 toward every w. The
  // difference term carries no power whatever R is, so the cap changes only how the side's
  // reflected light is spread over directions (where one strong representative would have
  // spread more than all of it into its lobe), never how much light there is. 0 for diffuse
  // materials and unset representatives. indirect selects rep_ind/C_ind/Ld_ind.
  Rgb glossy_weight(size_t s, bool indirect) const;
  // Reflected radiance difference term R_s ⊙ Δf_s(w_rep, wo) toward world direction wo, with
  // the capped R_s of glossy_weight (0 for diffuse materials, unset representatives, or wo on
  // the other hemisphere); Ld_s (or Ld_ind) plus this term is >= 0.
  Rgb difference_term(size_t s, Vec3 wo_world, bool indirect) const;
  // Reflected radiance of side s toward wo: Ld_s + difference_term (Ld_ind and the indirect
  // representative if `indirect`), per channel >= 0 (the cap makes it so up to float rounding,
  // which the max removes).
  Rgb reflected_radiance(size_t s, Vec3 wo_world, bool indirect) const;
  // The same from parts computed elsewhere: max(0, Ld + R ⊙ Δf(w_rep, wo)) per channel, with
  // mat and frame the side's material and Frame(side_normal), and R a glossy_weight (black: no
  // difference term). BasicMethod passes the R it froze at rebuild; given the same values it is
  // reflected_radiance bit for bit.
  Rgb reflected_radiance_with(Rgb Ld, Rgb R, uint32_t mat, const Frame& frame, Vec3 w_rep_world, Vec3 wo_world) const;
  // The normalised shape E_rep ⊙ Δf(w_rep, wo) / Lum(E_rep ⊙ Δa(w_rep)) of the indirect
  // representative (docs/DESIGN.md §8.3): the glossy eye term is C_ind times its average over steps.
  Rgb indirect_glossy_shape(size_t s, Vec3 wo_world) const;
  // The same normalised shape rep.E ⊙ Δf(rep.w, wo) / |Lum(rep.E ⊙ Δa(rep.w))| for any
  // representative `rep` of side s, in the side's geometric frame (0 for a diffuse material,
  // an unset rep, or rep.w or wo on the other hemisphere); the image pass evaluates its
  // snapshots of past representatives with it (render/image_pass.cpp).
  Rgb shape(const Representative& rep, size_t s, Vec3 wo_world) const;

  // Normal of side s (the patch's geometric normal, flipped for the back side).
  Vec3 side_normal(size_t s) const {
    Vec3 n = world_->patch(patch_of(s)).normal;
    return is_front(s) ? n : -n;
  }
  const World& world() const { return *world_; }

  // Bytes per patch of the state of a world of `patches` patches of which `glossy_patches` are
  // glossy, when `reached_sides_per_patch` sides per patch (at most 2) have a slot: both sides'
  // slot index and change bit, the reached sides' slots (SlotInfo and the absolute sums, and the
  // per-unit-b sums if `scaled`: a Metropolis solve), the glossy sides' GlossySide and the glossy
  // index (a bit and a fraction of a rank word per patch).
  static double bytes_per_patch(size_t patches, size_t glossy_patches, double reached_sides_per_patch,
                                bool scaled = true);
  // The same from this state's containers as allocated (their capacity).
  double bytes_per_patch() const;

 private:
  // R ⊙ Δf(w_rep, wo) in the side's frame; 0 for a black R or wo or w_rep below the surface.
  Rgb difference_with(Rgb R, uint32_t mat, const Frame& frame, Vec3 w_rep_world, Vec3 wo_world) const;
  static const GlossySide kNoGlossy;
  const World* world_;
  uint32_t add_slot(size_t s);
  void record_change(size_t s);
  // luminance_sums of slot k (packed: of the absolute sums it unpacks to).
  std::array<double, 2> slot_luminance_sums(size_t k) const {
    const auto lum = [](const Rgbd& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; };  // as luminance()
    if (packed_) {
      Rgbd m{};
      m += values_[k].Ld;
      return {0.0, lum(m)};
    }
    return {k < scaled_.size() ? lum(scaled_[k].main) : 0.0, lum(absolute_[k].main)};
  }
  // The packed values (materialize) back into absolute sums; values_ freed.
  void unpack();
  std::vector<uint32_t> slot_of_;     // per side: its slot or kNoSlot
  ChunkedVector<SideSums> absolute_;  // by slot
  ChunkedVector<SideSums> scaled_;    // by slot, once a per-unit-b sum exists (then every slot)
  ChunkedVector<SideState> values_;   // by slot, while packed_ (then absolute_, scaled_ empty)
  bool packed_ = false;
  ChunkedVector<SlotInfo> slot_info_;        // by slot: its side
  std::vector<GlossySide> glossy_;           // by glossy_index
  std::vector<uint64_t> glossy_bits_;        // bit p: patch p is glossy
  std::vector<uint32_t> glossy_rank_;        // glossy patches in the words before each word
  std::vector<uint32_t> glossy_slot_sides_;  // the sides of the glossy slots
  double b_ = 0, inv_n_ = 1;                 // the factors the sums are read with
  std::vector<uint64_t> touched_;            // per side: in changed_
  std::vector<SideChange> changes_;          // this epoch's changed sides
  bool reset_next_ = false;                  // touch_all_for_reset was called: begin_epoch resets
  uint64_t epoch_ = 0;
  std::array<double, 2> totals_ = {0, 0};
};

}  // namespace metrolux
