// The deposit fold and the estimate of b (docs/DESIGN.md §5.3, §7.2, §7.3).
#include "metrolux/solver/deposit_fold.h"

#include "metrolux/util/check.h"

#include <cmath>

namespace metrolux {

void record_deposit(const World& world, const Transfer& t, double weight, bool scaled, std::vector<Deposit>& out) {
  if (!(weight > 0)) return;
  DCHECK(t.valid);
  const uint32_t mat = world.material_id(RadianceState::patch_of(t.side));
  const Brdfs& brdfs = world.brdfs();
  const Rgb rho = brdfs.rho(mat, t.cos_x);
  const auto w = static_cast<float>(weight);
  Deposit d{};
  d.side = t.side;
  d.scaled = scaled;
  d.main = t.E * rho * (w * kInvPi);
  d.main_ind = t.E_ind * rho * (w * kInvPi);
  d.glossy = brdfs.material(mat).is_glossy();
  if (d.glossy) {
    const Rgb da = brdfs.delta_a(mat, t.cos_x);
    d.dlum = w * std::abs(luminance(t.E * da));
    d.dlum_ind = w * std::abs(luminance(t.E_ind * da));
    d.E = t.E;
    d.E_ind = t.E_ind;
    d.wi = t.wi_world;
  }
  out.push_back(d);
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

void DepositFold::add(const std::vector<Deposit>& deposits, double b, Rng& fold_rng, RadianceState& state) {
  const auto bf = static_cast<float>(b);
  for (const Deposit& d : deposits) {
    DCHECK(d.side < sums_.size());
    SideSums& s = sums_[d.side];
    (d.scaled ? s.main : s.main_abs) += d.main;
    (d.scaled ? s.main_ind : s.main_ind_abs) += d.main_ind;
    if (d.glossy) {
      (d.scaled ? s.c : s.c_abs) += d.dlum;
      (d.scaled ? s.c_ind : s.c_ind_abs) += d.dlum_ind;
      SideState& st = state.side(d.side);
      const float scale = d.scaled ? bf : 1.0f;
      offer(st.rep, d.E, d.wi, d.dlum * scale, fold_rng);
      offer(st.rep_ind, d.E_ind, d.wi, d.dlum_ind * scale, fold_rng);
    }
  }
}

DepositFold::Update DepositFold::update(RadianceState& state, double b, long long steps, bool burn_in) {
  Update out;
  if (steps <= 0) return out;
  if (!burn_in) post_burn_in_steps_ += steps;
  const double n = static_cast<double>(burn_in ? steps : post_burn_in_steps_);
  const double inv = 1.0 / n;
  const World& world = state.world();
  double change = 0, power = 0;
  for (size_t side = 0; side < sums_.size(); ++side) {
    SideState& st = state.side(side);
    SideSums& sum = sums_[side];
    const Rgb old = st.Ld;
    Rgbd m = sum.main, mi = sum.main_ind;
    m *= b;
    mi *= b;
    m += sum.main_abs;
    mi += sum.main_ind_abs;
    st.Ld = m.to_rgb(inv);
    st.Ld_ind = mi.to_rgb(inv);
    st.C = static_cast<float>((sum.c * b + sum.c_abs) * inv);
    st.C_ind = static_cast<float>((sum.c_ind * b + sum.c_ind_abs) * inv);
    CHECK_MSG(is_finite(st.Ld) && is_finite(st.Ld_ind) && std::isfinite(st.C) && std::isfinite(st.C_ind),
              "side {}: Ld ({}, {}, {}), C {} after {} steps with b = {}", side, st.Ld.r, st.Ld.g, st.Ld.b, st.C,
              steps, b);
    if (burn_in) sum = SideSums{};  // this iteration's estimate alone (Jacobi), then afresh
    const double area = world.patch(RadianceState::patch_of(side)).area;
    change += std::abs(luminance(st.Ld - old)) * area;
    power += luminance(st.Ld) * area;
  }
  out.reflected_power = kPi * power;
  out.relative_change = power > 0 ? change / power : 0.0;
  return out;
}

size_t DepositFold::bytes_per_patch() { return 2 * sizeof(SideSums); }

}  // namespace metrolux
