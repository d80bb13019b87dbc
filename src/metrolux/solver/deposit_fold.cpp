// The deposit fold and the estimate of b (docs/DESIGN.md §5.3, §7.2, §7.3).
#include "metrolux/solver/deposit_fold.h"

#include "metrolux/util/check.h"

#include <tbb/parallel_for.h>

#include <bit>
#include <cmath>

namespace metrolux {

void record_deposit(const World& world, const Transfer& t, double weight, bool scaled, DepositBuffer& out) {
  if (!(weight > 0)) return;
  DCHECK(t.valid);
  const auto w = static_cast<float>(weight);
  Deposit d{};
  d.side = t.side;
  d.scaled = scaled;
  d.main = t.rho * t.E * (w * kInvPi);
  d.main_ind = t.rho * t.E_ind * (w * kInvPi);
  if (!t.glossy_receiver) {
    out.push(d);
    return;
  }
  const uint32_t mat = world.material_id(RadianceState::patch_of(t.side));
  const Rgb da = world.brdfs().delta_a(mat, t.cos_x);
  GlossyDeposit g;
  g.dlum = w * std::abs(luminance(t.E * da));
  g.dlum_ind = w * std::abs(luminance(t.E_ind * da));
  g.E = t.E;
  g.E_ind = t.E_ind;
  g.wi = t.wi_world;
  out.push(d, &g);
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

void DepositFold::add(const DepositBuffer& buffer, double b, Rng& fold_rng, RadianceState& state) {
  const auto bf = static_cast<float>(b);
  size_t next_glossy = 0;
  for (const Deposit& d : buffer.deposits) {
    DCHECK(d.side < sums_.size());
    SideSums& s = sums_[d.side];
    active_[d.side / 64] |= uint64_t{1} << (d.side % 64);
    (d.scaled ? s.main : s.main_abs) += d.main;
    (d.scaled ? s.main_ind : s.main_ind_abs) += d.main_ind;
    if (d.glossy) {
      DCHECK(next_glossy < buffer.glossy.size());
      const GlossyDeposit& g = buffer.glossy[next_glossy++];
      GlossySide& st = state.glossy(d.side);
      GlossySums& gs = glossy_sums_[state.glossy_index(d.side)];
      (d.scaled ? gs.c : gs.c_abs) += g.dlum;
      (d.scaled ? gs.c_ind : gs.c_ind_abs) += g.dlum_ind;
      const float scale = d.scaled ? bf : 1.0f;
      offer(st.rep, g.E, g.wi, g.dlum * scale, fold_rng);
      offer(st.rep_ind, g.E_ind, g.wi, g.dlum_ind * scale, fold_rng);
    }
  }
}

namespace {

constexpr size_t kWordsPerBlock = 64;  // 4096 sides per block of the update (fixed: determinism)

bool is_zero(const SideState& st, const GlossySide& gs) {
  return is_black(st.Ld) && is_black(st.Ld_ind) && gs.C == 0 && gs.C_ind == 0;
}

}  // namespace

DepositFold::DepositFold(const RadianceState& state)
    : sums_(state.side_count()), glossy_sums_(state.glossy_side_count()), active_((state.side_count() + 63) / 64, 0) {
  for (size_t s = 0; s < state.side_count(); ++s)
    if (!is_zero(state.side(s), state.glossy(s))) active_[s / 64] |= uint64_t{1} << (s % 64);
}

DepositFold::Update DepositFold::update(RadianceState& state, double b, long long steps, bool burn_in,
                                        SourceDensities* densities) {
  Update out;
  if (steps <= 0) return out;
  if (!burn_in) post_burn_in_steps_ += steps;
  const double n = static_cast<double>(burn_in ? steps : post_burn_in_steps_);
  const double inv = 1.0 / n;
  const World& world = state.world();
  // Per block: (change, power), added in block order below.
  const size_t blocks = (active_.size() + kWordsPerBlock - 1) / kWordsPerBlock;
  partials_.assign(2 * blocks, 0.0);
  tbb::parallel_for(size_t{0}, blocks, [&](size_t block) {
    double change = 0, power = 0;
    const size_t word_end = std::min(active_.size(), (block + 1) * kWordsPerBlock);
    for (size_t word = block * kWordsPerBlock; word < word_end; ++word) {
      for (uint64_t bits = active_[word]; bits != 0; bits &= bits - 1) {
        const size_t side = word * 64 + static_cast<size_t>(std::countr_zero(bits));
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
        GlossySums* gsum = nullptr;
        GlossySide* gs = nullptr;
        float C = 0;
        if (state.has_glossy(side)) {
          const size_t g = state.glossy_index(side);
          gsum = &glossy_sums_[g];
          gs = &state.glossy(side);
          gs->C = static_cast<float>((gsum->c * b + gsum->c_abs) * inv);
          gs->C_ind = static_cast<float>((gsum->c_ind * b + gsum->c_ind_abs) * inv);
          C = gs->C;
          CHECK_MSG(std::isfinite(gs->C) && std::isfinite(gs->C_ind), "side {}: C {}, C_ind {} after {} steps with b = {}",
                    side, gs->C, gs->C_ind, steps, b);
        }
        CHECK_MSG(is_finite(st.Ld) && is_finite(st.Ld_ind), "side {}: Ld ({}, {}, {}), C {} after {} steps with b = {}",
                  side, st.Ld.r, st.Ld.g, st.Ld.b, C, steps, b);
        // Burn-in: this iteration's estimate alone (Jacobi), then afresh; a side whose sums
        // are now zero keeps its bit only while its radiance is non-zero.
        if (burn_in) {
          sum = SideSums{};
          if (gsum) *gsum = GlossySums{};
          if (is_zero(st, gs ? *gs : GlossySide{})) active_[word] &= ~(uint64_t{1} << (side % 64));
        }
        if (densities) densities->update(side);
        const double area = world.patch(RadianceState::patch_of(side)).area;
        change += std::abs(luminance(st.Ld - old)) * area;
        power += luminance(st.Ld) * area;
      }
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

double DepositFold::bytes_per_patch(size_t patches, size_t glossy_patches) {
  if (patches == 0) return 0.0;
  const double sides = 2.0 * static_cast<double>(patches);
  const double bytes = sides * sizeof(SideSums) + 2.0 * static_cast<double>(glossy_patches) * sizeof(GlossySums) +
                       static_cast<double>((2 * patches + 63) / 64) * sizeof(uint64_t);
  return bytes / static_cast<double>(patches);
}

double DepositFold::bytes_per_patch(size_t patches) const {
  if (patches == 0) return 0.0;
  const size_t bytes = sums_.capacity() * sizeof(SideSums) + glossy_sums_.capacity() * sizeof(GlossySums) +
                       active_.capacity() * sizeof(uint64_t) + partials_.capacity() * sizeof(double);
  return static_cast<double>(bytes) / static_cast<double>(patches);
}

}  // namespace metrolux
