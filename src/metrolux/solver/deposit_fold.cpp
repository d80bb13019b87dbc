// The deposit fold and the estimate of b (docs/DESIGN.md §5.3, §7.2, §7.3).
#include "metrolux/solver/deposit_fold.h"

#include "metrolux/util/check.h"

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

DepositFold::DepositFold(RadianceState& state) {
  CHECK_MSG(state.side_count() <= (size_t{1} << 31), "{} patch sides: more than a Deposit's 31-bit side holds",
            state.side_count());
  state.touch_all_for_reset();
}

void DepositFold::begin(RadianceState& state) {
  state.begin_epoch(reset_next_);
  reset_next_ = false;
  open_ = true;
}

namespace {
void add_weighted(SideSums& sums, const Deposit& d, float w) {
  sums.main += d.main * w;
  sums.main_ind += d.main_ind * w;
}
}  // namespace

void DepositFold::add(const DepositBuffer& buffer, double b, Rng& fold_rng, RadianceState& state) {
  if (!open_) begin(state);
  const auto bf = static_cast<float>(b);
  size_t next_glossy = 0;
  for (const Deposit& d : buffer.deposits) {
    DCHECK(d.side < state.side_count());
    const uint32_t k = state.slot(d.side);
    state.touch(d.side);
    const float ws = d.scaled_weight, wa = d.absolute_weight;
    if (ws > 0) add_weighted(state.scaled_sums(k), d, ws);
    if (wa > 0) add_weighted(state.absolute_sums(k), d, wa);
    if (d.glossy) {
      DCHECK(next_glossy < buffer.glossy.size());
      const GlossyDeposit& g = buffer.glossy[next_glossy++];
      GlossySide& st = state.glossy_by_index(state.glossy_index(d.side));
      st.c += g.dlum * ws;
      st.c_ind += g.dlum_ind * ws;
      st.c_abs += g.dlum * wa;
      st.c_ind_abs += g.dlum_ind * wa;
      // One candidate of the deposit's whole value, its per-unit-b part scaled to absolute.
      const float w = ws * bf + wa;
      offer(st.rep, g.E, g.wi, g.dlum * w, fold_rng);
      offer(st.rep_ind, g.E_ind, g.wi, g.dlum_ind * w, fold_rng);
    }
  }
}

namespace {
constexpr size_t kSortSlack = 4096;  // new slots besides half the sorted ones before a sort
}  // namespace

void DepositFold::end(RadianceState& state) {
  open_ = false;
  state.end_changes();
  const size_t slots = state.slot_count();
  // New slots are in fold order; once they are half as many as the ones in side order, all are
  // put in side order (amortised: a slot is moved O(log slots) times).
  if (slots > sorted_slots_ + sorted_slots_ / 2 + kSortSlack) {
    state.sort_slots();
    sorted_slots_ = slots;
  }
}

DepositFold::Update DepositFold::update(RadianceState& state, double b, long long steps, bool burn_in) {
  Update out;
  if (open_) end(state);
  if (steps <= 0) return out;
  if (!burn_in) post_burn_in_steps_ += steps;
  reset_next_ = burn_in;
  const double n = static_cast<double>(burn_in ? steps : post_burn_in_steps_);
  const double inv = 1.0 / n;
  const double b0 = state.factor_b(), inv0 = state.factor_inv_n();
  state.set_factors(b, inv);
  // The changed sides: exact, and their new sums (the others' are the totals less these).
  double change = 0, changed0 = 0, changed1 = 0;
  for (const SideChange& c : state.changes()) {
    const double l0 = c.area * c.lum[0], l1 = c.area * c.lum[1];
    changed0 += l0;
    changed1 += l1;
    change += std::abs((b * l0 + l1) * inv - c.old_area_luminance);
    bool finite = std::isfinite(l0) && std::isfinite(l1);
    if (c.glossy) finite = finite && std::isfinite(state.C(c.side, false)) && std::isfinite(state.C(c.side, true));
    if (!finite) {
      const SideState st = state.side(c.side);
      CHECK_MSG(finite, "side {}: Ld ({}, {}, {}), C {}, C_ind {} after {} steps with b = {}", c.side, st.Ld.r, st.Ld.g,
                st.Ld.b, state.C(c.side, false), state.C(c.side, true), steps, b);
    }
  }
  const std::array<double, 2>& total = state.total_area_luminance();
  const double u0 = std::max(0.0, total[0] - changed0), u1 = std::max(0.0, total[1] - changed1);
  const double d0 = b * inv - b0 * inv0, d1 = inv - inv0;
  change += d0 * d1 >= 0 ? std::abs(d0 * u0 + d1 * u1) : std::abs(d0) * u0 + std::abs(d1) * u1;
  const double power = std::max(0.0, (b * total[0] + total[1]) * inv);
  out.reflected_power = kPi * power;
  out.relative_change = power > 0 ? change / power : 0.0;
  return out;
}

}  // namespace metrolux
