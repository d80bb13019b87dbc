// The deposit fold, the estimate of b and the burn-in policy directly (docs/DESIGN.md §5.3,
// §7.2-7.4): the per-unit-b and absolute sums, burn-in estimates that start afresh and the
// running average after them, the pooled b̄ and b̃, the representative replacement rule, and
// the burn-in counts.
#include "metrolux/solver/burn_in.h"
#include "metrolux/solver/deposit_fold.h"
#include "solver_test_util.h"

#include <gtest/gtest.h>

namespace metrolux::test {
namespace {

// A deposit of weight 1, per unit b (scaled) or absolute.
Deposit diffuse_deposit(uint32_t side, bool scaled, float main, float main_ind) {
  Deposit d{};
  d.side = side;
  (scaled ? d.scaled_weight : d.absolute_weight) = 1.0f;
  d.main = Rgb{main};
  d.main_ind = Rgb{main_ind};
  return d;
}

DepositBuffer buffer(std::initializer_list<Deposit> deposits) {
  DepositBuffer b;
  for (const Deposit& d : deposits) b.push(d);
  return b;
}

DepositBuffer glossy_buffer(const Deposit& d, const GlossyDeposit& g) {
  DepositBuffer b;
  b.push(d, &g);
  return b;
}

World glossy_furnace() {
  Scene scene = make_builtin_scene("furnace");
  for (Material& m : scene.materials) {
    m.kd = Rgb{0.3f};
    m.ks = Rgb{0.4f};
    m.exponent = 20;
  }
  return World(std::move(scene));
}

// A transfer onto glossy side `side` (of patch 1) at cos_x, as BasicMethod::map leaves it.
Transfer glossy_transfer(const World& world, uint32_t side, float cos_x) {
  Transfer t;
  t.valid = true;
  t.side = side;
  t.E = Rgb{2.0f, 1.0f, 0.5f};
  t.E_ind = Rgb{1.0f, 0.5f, 0.25f};
  t.cos_x = cos_x;
  t.wi_world = Vec3{0, 0, 1};
  t.rho = world.brdfs().rho(world.material_id(1), cos_x);
  t.glossy_receiver = true;
  return t;
}

TEST(DepositFold, BurnInIsTheIterationAloneThenTheRunningAverageScaledByTheLatestB) {
  const World world = make_world("furnace");
  RadianceState state(world);
  DepositFold fold(state);
  Rng rng(1, 0);
  // Burn-in iteration: (1 * per-unit-b + absolute) / its steps.
  fold.add(buffer({diffuse_deposit(0, true, 1, 0.5f), diffuse_deposit(0, false, 3, 1)}), 1.0, rng, state);
  fold.update(state, 1.0, 4, /*burn_in=*/true);
  EXPECT_FLOAT_EQ(state.side(0).Ld.g, 1.0f);
  EXPECT_FLOAT_EQ(state.side(0).Ld_ind.g, 0.375f);
  // A second burn-in iteration does not see the first one's sums.
  fold.add(buffer({diffuse_deposit(0, false, 2, 0)}), 1.0, rng, state);
  fold.update(state, 1.0, 2, true);
  EXPECT_FLOAT_EQ(state.side(0).Ld.g, 1.0f);
  // After the burn-in: the average over all post-burn-in steps, per-unit-b sums times the b given.
  fold.add(buffer({diffuse_deposit(0, true, 1, 0)}), 3.0, rng, state);
  fold.update(state, 3.0, 2, false);
  EXPECT_FLOAT_EQ(state.side(0).Ld.g, 1.5f);
  fold.add(buffer({diffuse_deposit(0, true, 1, 0), diffuse_deposit(0, false, 1, 0)}), 5.0, rng, state);
  const DepositFold::Update u = fold.update(state, 5.0, 2, false);
  EXPECT_FLOAT_EQ(state.side(0).Ld.g, (5.0f * 2 + 1) / 4);
  const double area = world.patch(0).area;
  EXPECT_NEAR(u.reflected_power, kPi * area * 2.75, 1e-6 * u.reflected_power);
  EXPECT_NEAR(u.relative_change, (2.75 - 1.5) / 2.75, 1e-6);
  for (size_t s = 1; s < state.side_count(); ++s) ASSERT_TRUE(is_black(state.side(s).Ld)) << s;
  // An iteration without steps changes nothing.
  fold.update(state, 100.0, 0, false);
  EXPECT_FLOAT_EQ(state.side(0).Ld.g, 2.75f);
}

TEST(DepositFold, RecordDepositWeighsTheMainPartAndKeepsTheGlossySample) {
  const World world = glossy_furnace();
  Transfer t = glossy_transfer(world, 3, 0.8f);
  const uint32_t mat = world.material_id(1);
  const Rgb rho = t.rho;
  DepositBuffer out;
  record_deposit(world, t, 0.0, 0.0, out);
  EXPECT_TRUE(out.empty()) << "zero weights deposit nothing";
  record_deposit(world, t, 0.5, 0.25, out);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out.glossy.size(), 1u);
  const Deposit& d = out.deposits[0];
  const GlossyDeposit& g = out.glossy[0];
  EXPECT_EQ(d.side, 3u);
  EXPECT_TRUE(d.glossy);
  EXPECT_EQ(d.scaled_weight, 0.5f);
  EXPECT_EQ(d.absolute_weight, 0.25f);
  EXPECT_NEAR(d.main.r, 2.0f * rho.r * kInvPi, 1e-6f);
  EXPECT_NEAR(d.main_ind.b, 0.25f * rho.b * kInvPi, 1e-6f);
  EXPECT_NEAR(g.dlum, std::abs(luminance(t.E * world.brdfs().delta_a(mat, 0.8f))), 1e-6f);
  EXPECT_TRUE(g.E == t.E);
  // A diffuse receiver records no glossy part.
  t.glossy_receiver = false;
  record_deposit(world, t, 0.0, 0.5, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FALSE(out.deposits[1].glossy);
  EXPECT_EQ(out.deposits[1].scaled_weight, 0.0f);
  EXPECT_EQ(out.glossy.size(), 1u);
}

// A chain's state deposit (StateDeposit) folds to the sums of the per-step deposits it stands
// for: main, main_ind and the C sums of a glossy receiver, per unit b and absolute.
TEST(DepositFold, StateDepositFoldsToTheSumsOfItsStepsDeposits) {
  const World world = glossy_furnace();
  const Transfer t = glossy_transfer(world, 2, 0.6f);
  const double steps[][2] = {{0.3, 0.7}, {0.25, 0}, {0.125, 0}, {0, 0}, {0.5, 0}};  // (scaled, absolute)
  DepositBuffer one_by_one, coalesced;
  StateDeposit held;
  held.start(world, t, steps[0][0], steps[0][1]);
  for (const auto& w : steps) record_deposit(world, t, w[0], w[1], one_by_one);
  for (size_t k = 1; k < std::size(steps); ++k) held.add(steps[k][0], steps[k][1]);
  held.flush(coalesced);
  held.flush(coalesced);  // nothing left
  ASSERT_EQ(coalesced.size(), 1u);
  EXPECT_EQ(one_by_one.size(), 4u);
  const double b = 3.0;
  auto fold = [&](const DepositBuffer& buffer) {
    RadianceState state(world);
    DepositFold f(state);
    Rng rng(7, 0);
    f.add(buffer, b, rng, state);
    f.update(state, b, 2, false);
    return state;
  };
  const RadianceState a = fold(one_by_one), c = fold(coalesced);
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_NEAR(c.side(2).Ld[ch], a.side(2).Ld[ch], 1e-6f * a.side(2).Ld[ch]);
    EXPECT_NEAR(c.side(2).Ld_ind[ch], a.side(2).Ld_ind[ch], 1e-6f * a.side(2).Ld_ind[ch]);
  }
  EXPECT_GT(a.C(2, false), 0.0f);
  EXPECT_NEAR(c.C(2, false), a.C(2, false), 1e-6f * a.C(2, false));
  EXPECT_NEAR(c.C(2, true), a.C(2, true), 1e-6f * a.C(2, true));
  // The one candidate has the whole value: b * per-unit-b weights + absolute ones.
  EXPECT_NEAR(c.glossy(2).rep.value, (1.175 * b + 0.7) * coalesced.glossy[0].dlum, 1e-5);
}

TEST(DepositFold, RepresentativeTakesStrongerCandidatesAndWeakerOnesByTheirRatio) {
  const World world = glossy_furnace();
  RadianceState state(world);
  DepositFold fold(state);
  Rng rng(2, 0);
  const Deposit d = diffuse_deposit(0, true, 1, 0);
  GlossyDeposit g{};
  g.dlum = 0.5f;
  g.E = Rgb{1.0f};
  g.wi = world.patch(0).normal;
  fold.add(glossy_buffer(d, g), 2.0, rng, state);  // per unit b: value 0.5 * b
  EXPECT_FLOAT_EQ(state.glossy(0).rep.value, 1.0f);
  // A weaker absolute candidate of value 0.25 replaces a representative of value 1 a quarter of
  // the time.
  Deposit weak = d;
  weak.scaled_weight = 0;
  weak.absolute_weight = 1;
  GlossyDeposit gweak = g;
  gweak.dlum = 0.25f;
  gweak.E = Rgb{7.0f};
  int replaced = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    state.glossy(0).rep = Representative{Rgb{1.0f}, g.wi, 1.0f};
    fold.add(glossy_buffer(weak, gweak), 2.0, rng, state);
    replaced += state.glossy(0).rep.E.r == 7.0f;
  }
  EXPECT_LT(std::abs(replaced - 0.25 * n), 5.0 * std::sqrt(n * 0.25 * 0.75)) << replaced;
  GlossyDeposit gstrong = gweak;
  gstrong.dlum = 3.0f;
  gstrong.E = Rgb{9.0f};
  fold.add(glossy_buffer(weak, gstrong), 2.0, rng, state);
  EXPECT_FLOAT_EQ(state.glossy(0).rep.E.r, 9.0f);
  EXPECT_FLOAT_EQ(state.glossy(0).rep.value, 3.0f);
}

TEST(NormalisationEstimate, PoolsTheMetropolisIterationsAndGivesBTilde) {
  NormalisationEstimate b;
  EXPECT_EQ(b.b_tilde(), 0.0);
  EXPECT_EQ(b.add_iteration({10.0, 5}, /*metropolis=*/false), 1.0) << "shooting deposits are absolute";
  EXPECT_EQ(b.b_tilde(), 2.0);
  EXPECT_EQ(b.add_iteration({30.0, 10}, true), 3.0);
  EXPECT_EQ(b.b_tilde(), 3.0);
  EXPECT_EQ(b.add_iteration({10.0, 10}, true), 2.0) << "(30 + 10) / (10 + 10): pooled, not the last mean";
  EXPECT_EQ(b.add_iteration({8.0, 2}, false), 1.0);
  EXPECT_EQ(b.b_tilde(), 4.0);
  ImportanceSum s;
  Transfer t;
  s.add(t);  // no transfer: counts with I = 0
  t.valid = true;
  t.importance = 3.0f;
  s.add(t);
  EXPECT_EQ(s.count, 2);
  EXPECT_EQ(s.mean(), 1.5);
}

TEST(BurnInPolicy, ExplicitAutomaticAndDecidedAfterTheFirstIterationUnderATimeBudget) {
  EXPECT_EQ(automatic_burn_in(0.5, 1000), 10);  // ceil(ln 1e-3 / ln 0.5) = 10
  EXPECT_EQ(automatic_burn_in(0.5, 20), 6);     // at most 30% of the iterations
  EXPECT_EQ(automatic_burn_in(0.0, 1000), 40);
  EXPECT_EQ(automatic_burn_in(0.999, 1000), 40);
  EXPECT_EQ(automatic_burn_in(0.01, 1000), 2);
  // A carried-over start at relative error 0.1 needs two of the three orders of magnitude.
  EXPECT_EQ(automatic_burn_in(0.5, 1000, 0.1), 7);  // ceil(ln 1e-2 / ln 0.5)
  EXPECT_EQ(automatic_burn_in(0.0, 1000, 0.1), 27);
  EXPECT_EQ(automatic_burn_in(0.5, 1000, 1e-4), 1);

  const World world = make_world("furnace");
  EXPECT_NEAR(mean_albedo(world), 0.5, 1e-6);

  SolverOptions o;
  o.burn_in = BurnIn::fixed(3);
  BurnInPolicy fixed(o, 0.5, 1000);
  EXPECT_TRUE(fixed.is_burn_in(2));
  EXPECT_FALSE(fixed.is_burn_in(3));
  EXPECT_EQ(fixed.count_among(2), 2);

  o.burn_in = BurnIn{};  // automatic
  o.rays = 100 * 1000;
  BurnInPolicy by_rays(o, 0.5, 1000);  // 100 iterations expected
  EXPECT_TRUE(by_rays.is_burn_in(9));
  EXPECT_FALSE(by_rays.is_burn_in(10));

  o.time_seconds = 10;
  BurnInPolicy by_time(o, 0.5, 1000);
  EXPECT_TRUE(by_time.is_burn_in(0));
  EXPECT_EQ(by_time.count_among(0), 0);
  by_time.iteration_ended(0.5);  // 20 iterations expected: 30% of them
  EXPECT_EQ(by_time.count_among(100), 6);
  EXPECT_FALSE(by_time.is_burn_in(6));
  by_time.iteration_ended(100.0);  // decided once
  EXPECT_EQ(by_time.count_among(100), 6);
  BurnInPolicy slow(o, 0.5, 1000);
  slow.iteration_ended(20.0);  // the first iteration alone took the budget: still 1
  EXPECT_EQ(slow.count_among(5), 1);
}

}  // namespace
}  // namespace metrolux::test
