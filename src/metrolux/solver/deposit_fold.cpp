// The deposit fold and the estimate of b (docs/DESIGN.md §5.3, §7.2, §7.3).
#include "metrolux/solver/deposit_fold.h"

#include "metrolux/util/check.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace metrolux {

namespace {

// The unweighted deposit of transfer t (valid) into d, and its glossy part into *g if its
// receiver is glossy (g must then be given).
void make_deposit(const World& world, const Transfer& t, Deposit& d, GlossyDeposit* g) {
  DCHECK(t.valid);
  DCHECK(t.glossy_receiver == (g != nullptr));
  d.side = t.side;
  d.glossy = t.glossy_receiver;
  d.main = t.rho * t.E * kInvPi;
  d.main_ind = t.rho * t.E_ind * kInvPi;
  if (!g) return;
  const uint32_t mat = world.material_id(RadianceState::patch_of(t.side));
  const Rgb da = world.brdfs().delta_a(mat, t.cos_x);
  g->dlum = std::abs(luminance(t.E * da));
  g->dlum_ind = std::abs(luminance(t.E_ind * da));
  g->E = t.E;
  g->E_ind = t.E_ind;
  g->wi = t.wi_world;
}

// d's weights (at least one > 0).
void set_weights(Deposit& d, double scaled_weight, double absolute_weight) {
  d.scaled_weight = scaled_weight > 0 ? static_cast<float>(scaled_weight) : 0.0f;
  d.absolute_weight = absolute_weight > 0 ? static_cast<float>(absolute_weight) : 0.0f;
}

bool any_weight(double scaled_weight, double absolute_weight) { return scaled_weight > 0 || absolute_weight > 0; }

}  // namespace

// Written in place in the buffer (a Deposit built beside it and copied in cost shooting a
// twelfth of its time at 22k patches, in partial-store stalls).
void record_deposit(const World& world, const Transfer& t, double scaled_weight, double absolute_weight,
                    DepositBuffer& out) {
  if (!any_weight(scaled_weight, absolute_weight)) return;
  Deposit& d = out.deposits.emplace_back();
  make_deposit(world, t, d, t.glossy_receiver ? &out.glossy.emplace_back() : nullptr);
  set_weights(d, scaled_weight, absolute_weight);
}

void StateDeposit::start(const World& world, const Transfer& t, double scaled_weight, double absolute_weight) {
  active_ = true;
  make_deposit(world, t, d_, t.glossy_receiver ? &g_ : nullptr);
  scaled_ = scaled_weight;
  absolute_ = absolute_weight;
}

void StateDeposit::flush(DepositBuffer& out) {
  if (active_ && any_weight(scaled_, absolute_)) {
    Deposit d = d_;
    set_weights(d, scaled_, absolute_);
    out.push(d, d.glossy ? &g_ : nullptr);
  }
  scaled_ = absolute_ = 0;
}

double NormalisationEstimate::add_iteration(const ImportanceSum& samples, bool metropolis) {
  if (!metropolis) {
    b_tilde_ = samples.mean();
    return 1.0;
  }
  pooled_ += samples;
  const double b = pooled_.mean();
  CHECK_MSG(std::isfinite(b) && b >= 0, "b = {} from {} uniform samples", b, pooled_.count);
  b_tilde_ = b;
  return b;
}

namespace {

// Representative replacement (paper §2.4): a candidate at least as strong replaces it, a weaker
// one with probability equal to the ratio.
void offer(Representative& rep, Rgb E, Vec3 wi, float value, Rng& rng) {
  if (!(value > 0)) return;
  if (value >= rep.value || rng.uniform() * rep.value < value) rep = {E, wi, value};
}

}  // namespace

DepositFold::DepositFold(const RadianceState& state)
    : absolute_(state.side_count()), scaled_(state.side_count()), glossy_sums_(state.glossy_side_count()) {
  CHECK_MSG(state.side_count() <= (size_t{1} << 31), "{} patch sides: more than a Deposit's 31-bit side holds",
            state.side_count());
}

void DepositFold::add(const DepositBuffer& buffer, double b, Rng& fold_rng, RadianceState& state) {
  const auto bf = static_cast<float>(b);
  size_t next_glossy = 0;
  for (const Deposit& d : buffer.deposits) {
    DCHECK(d.side < state.side_count());
    const uint32_t k = state.slot(d.side);
    if (k >= absolute_.size()) {
      absolute_.grow_to(k + 1);
      if (!scaled_.empty()) scaled_.grow_to(k + 1);
    }
    const float ws = d.scaled_weight, wa = d.absolute_weight;
    if (ws > 0) {
      if (scaled_.size() <= k) scaled_.grow_to(absolute_.size());
      scaled_[k].add(d, ws);
    }
    if (wa > 0) absolute_[k].add(d, wa);
    if (d.glossy) {
      DCHECK(next_glossy < buffer.glossy.size());
      const GlossyDeposit& g = buffer.glossy[next_glossy++];
      const size_t gi = state.glossy_index(d.side);
      GlossySide& st = state.glossy_by_index(gi);
      GlossySums& gs = glossy_sums_[gi];
      gs.c += g.dlum * ws;
      gs.c_ind += g.dlum_ind * ws;
      gs.c_abs += g.dlum * wa;
      gs.c_ind_abs += g.dlum_ind * wa;
      // One candidate of the deposit's whole value, its per-unit-b part scaled to absolute.
      const float w = ws * bf + wa;
      offer(st.rep, g.E, g.wi, g.dlum * w, fold_rng);
      offer(st.rep_ind, g.E_ind, g.wi, g.dlum_ind * w, fold_rng);
    }
  }
}

namespace {

constexpr size_t kSlotsPerBlock = 4096;  // slots per block of the update (fixed: determinism)
constexpr size_t kGlossyAhead = 8;       // slots between a glossy side's prefetch and its update

}  // namespace

DepositFold::Update DepositFold::update(RadianceState& state, double b, long long steps, bool burn_in) {
  Update out;
  if (steps <= 0) return out;
  if (!burn_in) post_burn_in_steps_ += steps;
  const double n = static_cast<double>(burn_in ? steps : post_burn_in_steps_);
  const double inv = 1.0 / n;
  // Slots given by others than add (a start, a value set directly) have zero sums.
  const size_t slots = state.slot_count();
  absolute_.grow_to(slots);
  if (!scaled_.empty()) scaled_.grow_to(slots);
  // New slots are in fold order; once they are half as many as the ones in side order, all are
  // put in side order (amortised: a slot is moved O(log slots) times).
  if (slots > sorted_slots_ + sorted_slots_ / 2 + kSlotsPerBlock) {
    std::vector<uint32_t> order;
    state.sort_slots(order);
    absolute_.permute(order);
    scaled_.permute(order);
    sorted_slots_ = slots;
  }
  const bool has_scaled = !scaled_.empty();
  // Per block: (change, power), added in block order below.
  const size_t blocks = (slots + kSlotsPerBlock - 1) / kSlotsPerBlock;
  partials_.assign(2 * blocks, 0.0);
  tbb::parallel_for(size_t{0}, blocks, [&](size_t block) {
    double change = 0, power = 0;
    const size_t end = std::min(slots, (block + 1) * kSlotsPerBlock);
    for (size_t k = block * kSlotsPerBlock; k < end; ++k) {
      // The glossy sides' sums and state are by glossy index, not by slot: fetched ahead (the
      // slots not yet in side order reach them at random).
      if (k + kGlossyAhead < end) {
        const SlotInfo& ahead = state.slot_info(k + kGlossyAhead);
        if (ahead.glossy) {
          const size_t g = state.glossy_index(ahead.side);
          __builtin_prefetch(&glossy_sums_[g]);
          __builtin_prefetch(&state.glossy_by_index(g));
        }
      }
      const SlotInfo& info = state.slot_info(k);
      const size_t side = info.side;
      SideState& st = state.slot_state(k);
      Sums& abs = absolute_[k];
      const Rgb old = st.Ld;
      Rgbd m{}, mi{};
      if (has_scaled) {
        m = scaled_[k].main;
        mi = scaled_[k].main_ind;
        m *= b;
        mi *= b;
      }
      m += abs.main;
      mi += abs.main_ind;
      st.Ld = m.to_rgb(inv);
      st.Ld_ind = mi.to_rgb(inv);
      GlossySums* gsum = nullptr;
      float C = 0;
      if (info.glossy) {
        const size_t g = state.glossy_index(side);
        gsum = &glossy_sums_[g];
        GlossySide& gs = state.glossy_by_index(g);
        gs.C = static_cast<float>((gsum->c * b + gsum->c_abs) * inv);
        gs.C_ind = static_cast<float>((gsum->c_ind * b + gsum->c_ind_abs) * inv);
        C = gs.C;
        CHECK_MSG(std::isfinite(gs.C) && std::isfinite(gs.C_ind), "side {}: C {}, C_ind {} after {} steps with b = {}",
                  side, gs.C, gs.C_ind, steps, b);
      }
      CHECK_MSG(is_finite(st.Ld) && is_finite(st.Ld_ind), "side {}: Ld ({}, {}, {}), C {} after {} steps with b = {}",
                side, st.Ld.r, st.Ld.g, st.Ld.b, C, steps, b);
      // Burn-in: this iteration's estimate alone (Jacobi), then afresh.
      if (burn_in) {
        abs = Sums{};
        if (has_scaled) scaled_[k] = Sums{};
        if (gsum) *gsum = GlossySums{};
      }
      const double area = info.area;
      change += std::abs(luminance(st.Ld - old)) * area;
      power += luminance(st.Ld) * area;
    }
    partials_[2 * block] = change;
    partials_[2 * block + 1] = power;
  });
  double change = 0, power = 0;
  for (size_t block = 0; block < blocks; ++block) {
    change += partials_[2 * block];
    power += partials_[2 * block + 1];
  }
  out.reflected_power = kPi * power;
  out.relative_change = power > 0 ? change / power : 0.0;
  return out;
}

double DepositFold::bytes_per_patch(size_t patches, size_t glossy_patches, double reached_sides_per_patch, bool scaled) {
  if (patches == 0) return 0.0;
  const double bytes = reached_sides_per_patch * static_cast<double>(patches) * sizeof(Sums) * (scaled ? 2.0 : 1.0) +
                       2.0 * static_cast<double>(glossy_patches) * sizeof(GlossySums);
  return bytes / static_cast<double>(patches);
}

double DepositFold::bytes_per_patch(size_t patches) const {
  if (patches == 0) return 0.0;
  const size_t bytes = absolute_.capacity_bytes() + scaled_.capacity_bytes() + glossy_sums_.capacity() * sizeof(GlossySums) +
                       partials_.capacity() * sizeof(double);
  return static_cast<double>(bytes) / static_cast<double>(patches);
}

}  // namespace metrolux
