// Same seed and chain count: the same radiance, bit for bit, whatever the thread count.
#include "solver_test_util.h"

#include <gtest/gtest.h>

#include <cstring>

namespace metrolux::test {
namespace {

bool identical(const RadianceState& a, const RadianceState& b) {
  if (a.side_count() != b.side_count()) return false;
  for (size_t s = 0; s < a.side_count(); ++s) {
    const SideState x = a.side(s), y = b.side(s);
    const GlossySide &gx = a.glossy(s), &gy = b.glossy(s);
    if (!(x.Ld == y.Ld) || !(x.Ld_ind == y.Ld_ind) || a.C(s, false) != b.C(s, false) || a.C(s, true) != b.C(s, true) ||
        !(gx.rep.E == gy.rep.E) || gx.rep.value != gy.rep.value)
      return false;
  }
  return true;
}

class Determinism : public ::testing::TestWithParam<SolverMethod> {};

TEST_P(Determinism, SameSeedSameChainsSameResultAcrossThreadCounts) {
  World world = make_world("cornell", 800);
  SolverOptions o;
  o.method = GetParam();
  o.rays = 120000;
  o.seed = 7;
  o.chains = 8;
  o.threads = 1;
  RadianceState a = solve(world, o);
  o.threads = 2;
  RadianceState b = solve(world, o);
  RadianceState c = solve(world, o);
  EXPECT_TRUE(identical(a, b));
  EXPECT_TRUE(identical(b, c));
  o.seed = 8;
  RadianceState d = solve(world, o);
  EXPECT_FALSE(identical(a, d)) << "a different seed must give a different estimate";
}

// The stratified sequences (docs/DESIGN.md §6.6) are seeded per chain and iteration: on by
// default for Metropolis (above), here for shooting, and they change the result.
TEST(Determinism, StratifiedShootingIsTheSameAcrossThreadCountsAndNotThePlainOne) {
  World world = make_world("cornell", 800);
  SolverOptions o;
  o.method = SolverMethod::shooting;
  o.stratified_shooting = true;
  o.rays = 120000;
  o.chains = 8;
  o.threads = 1;
  RadianceState a = solve(world, o);
  o.threads = 2;
  EXPECT_TRUE(identical(a, solve(world, o)));
  o.stratified_shooting = false;
  EXPECT_FALSE(identical(a, solve(world, o)));
  EXPECT_TRUE(SolverOptions{}.stratified_independent_steps) << "the Metropolis case above tests the default";
}

INSTANTIATE_TEST_SUITE_P(Methods, Determinism, ::testing::Values(SolverMethod::metropolis, SolverMethod::shooting),
                         [](const auto& param_info) { return std::string(to_string(param_info.param)); });

}  // namespace
}  // namespace metrolux::test
