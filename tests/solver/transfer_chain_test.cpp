// One chain's steps (docs/DESIGN.md §5.2, §6.2): with the paper's estimator (no large-step MIS)
// every Metropolis step deposits main-part luminance (1 - a) I / I + a I_t / I_t = 1 per unit b,
// whichever proposals the chain makes. The chain coalesces the deposits of a state it stays on
// (StateDeposit); a weight lost, counted twice or given to the wrong transfer (the state after
// the move instead of the one before) breaks the sum. Also: the rays the chain counts.
#include "metrolux/solver/transfer_chain.h"
#include "solver_test_util.h"

#include <gtest/gtest.h>

namespace metrolux::test {
namespace {

// Sum over the chain's deposits of Lum(main) times its per-unit-b weight, after `steps` steps of
// an iteration, with (connection) or without receiver-driven proposals.
void expect_one_unit_of_luminance_per_step(bool connection, long long steps) {
  const World world = make_world("cornell", 300);
  RadianceState state(world);
  for (size_t s = 0; s < state.side_count(); ++s)
    state.set_side(s, SideState{Rgb(0.1f + 0.05f * static_cast<float>(s % 5)), Rgb{0}});
  const BasicMethod basic(world, state);
  const ReceiverConnection conn(world, state, basic, 0.0, 0.6);
  MetropolisStepOptions o;
  o.large_step_mis = false;  // the paper's b F / I: a constant luminance per step
  o.local_small_steps = true;
  if (connection) {
    o.connection = &conn;
    o.connection_share = o.gathering_share = 0.2;
  }
  TransferChain c;
  c.chain = MetropolisChain<Transfer>(Rng(3, 1), ChainParameters{0.5, 0.1});
  // Two iterations: the second carries the state over (and must flush the first's at its end).
  for (int it = 0; it < 2; ++it) {
    run_metropolis_steps(world, basic, nullptr, o, c, steps, nullptr);
    ASSERT_EQ(c.tally.steps, steps);
    EXPECT_GT(c.tally.accepted, steps / 10);
    EXPECT_LT(c.tally.accepted, steps);
    double sum = 0;
    size_t rejected_records = 0;
    for (const Deposit& d : c.deposits.deposits) {
      EXPECT_EQ(d.absolute_weight, 0.0f);
      sum += static_cast<double>(luminance(d.main)) * d.scaled_weight;
    }
    rejected_records = c.deposits.size() - static_cast<size_t>(c.tally.accepted);
    EXPECT_NEAR(sum, static_cast<double>(steps), 1e-5 * static_cast<double>(steps)) << "iteration " << it;
    // One deposit per move, one per rejected proposal that reached something, one at the end:
    // fewer than the up to two per step of depositing step by step.
    EXPECT_LE(c.deposits.size(), static_cast<size_t>(steps) + 1);
    EXPECT_LE(rejected_records, static_cast<size_t>(steps - c.tally.accepted) + 1);
    if (it == 0) continue;
    // The second iteration carries its state over with one ray; a gathering step (a tenth of
    // the steps here) casts two.
    if (connection) {
      EXPECT_GT(c.tally.rays - steps - 1, steps / 20) << "gathering steps count their second ray";
      EXPECT_LT(c.tally.rays - steps - 1, steps / 6);
    } else {
      EXPECT_EQ(c.tally.rays, steps + 1);
    }
  }
}

TEST(TransferChain, EveryStepDepositsOneUnitOfLuminanceWithUniformAndSmallSteps) {
  expect_one_unit_of_luminance_per_step(false, 3000);
}

TEST(TransferChain, EveryStepDepositsOneUnitOfLuminanceWithReceiverDrivenSteps) {
  expect_one_unit_of_luminance_per_step(true, 3000);
}

}  // namespace
}  // namespace metrolux::test
