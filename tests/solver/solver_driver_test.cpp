// The iteration driver (solver.cpp, docs/DESIGN.md §7): the stats add up over the iterations
// (steps, rays, acceptance counted once), burn-in iterations come first and are as many as
// reported, the options' checks name what is wrong, and while the solver runs the reproduction
// context of a failed CHECK names the scene, the seed and the iteration.
#include "metrolux/util/check.h"
#include "metrolux/util/error.h"
#include "solver_test_util.h"

#include <gtest/gtest.h>

namespace metrolux::test {
namespace {

TEST(SolverDriver, StatsAddUpOverTheIterationsAndBurnInComesFirst) {
  const World world = make_world("cornell", 300);
  for (SolverMethod method : {SolverMethod::metropolis, SolverMethod::shooting}) {
    SolverOptions o;
    o.method = method;
    o.rays = 60000;
    o.burn_in = BurnIn::fixed(4);
    SolverStats stats;
    std::vector<std::string> contexts;
    SolverCallbacks cb;
    cb.on_iteration = [&](const RadianceState&, const IterationStats&) { contexts.push_back(reproduction_context()); };
    solve(world, o, &stats, cb);
    ASSERT_EQ(static_cast<int>(stats.per_iteration.size()), stats.iterations);
    EXPECT_EQ(stats.burn_in_iterations, 4);
    long long steps = 0, rays = 0;
    for (const IterationStats& is : stats.per_iteration) {
      EXPECT_EQ(is.burn_in, is.index < 4) << is.index;
      steps += is.steps;
      rays += is.rays;
      if (is.burn_in || method == SolverMethod::shooting) {
        EXPECT_EQ(is.acceptance, 1.0);
        EXPECT_EQ(is.b, 1.0);
      } else {
        EXPECT_GT(is.acceptance, 0.0);
        EXPECT_LT(is.acceptance, 1.0);
        EXPECT_GT(is.b, 0.0);
      }
    }
    EXPECT_EQ(steps, stats.steps);
    EXPECT_EQ(stats.steps, o.rays);
    EXPECT_EQ(rays, stats.rays);
    EXPECT_GE(stats.rays, stats.steps);
    EXPECT_EQ(stats.proposed, stats.steps);
    EXPECT_NEAR(stats.acceptance_rate, static_cast<double>(stats.accepted) / static_cast<double>(stats.proposed),
                1e-15);
    EXPECT_NEAR(static_cast<double>(stats.large_steps) / stats.steps,
                method == SolverMethod::shooting
                    ? 1.0
                    : o.large_step_probability +
                          (1 - o.large_step_probability) * 4 * stats.per_iteration[0].steps / stats.steps,
                0.02);
    ASSERT_EQ(contexts.size(), stats.per_iteration.size());
    EXPECT_NE(contexts.back().find(fmt::format("while solving 'cornell' (method {}, seed 1, 4 chains), iteration {}",
                                               to_string(method), stats.iterations - 1)),
              std::string::npos)
        << contexts.back();
  }
  EXPECT_EQ(reproduction_context().find("solving"), std::string::npos) << "the scope ends with solve()";
}

TEST(SolverDriver, AutomaticBurnInUnderATimeBudgetIsDecidedAfterTheFirstIteration) {
  const World world = make_world("cornell", 300);
  SolverOptions o;
  o.time_seconds = 0.3;
  o.steps_per_iteration = 4096;
  SolverStats stats;
  solve(world, o, &stats);
  ASSERT_GE(stats.iterations, 1);
  EXPECT_GE(stats.burn_in_iterations, 1);
  for (const IterationStats& is : stats.per_iteration) EXPECT_EQ(is.burn_in, is.index < stats.burn_in_iterations);
}

TEST(SolverDriver, AbsurdOptionsAreErrorsNamingTheOption) {
  const World world = make_world("cornell", 300);
  auto message = [&](SolverOptions o) {
    try {
      solve(world, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SolverOptions o;
  o.chains = 0;
  EXPECT_NE(message(o).find("chains"), std::string::npos);
  o = {};
  o.large_step_probability = 0;
  EXPECT_NE(message(o).find("probability"), std::string::npos);
  o = {};
  o.small_step_size = 1.5;
  EXPECT_NE(message(o).find("size"), std::string::npos);
  o = {};
  o.rays = 0;
  EXPECT_NE(message(o).find("rays"), std::string::npos);
}

}  // namespace
}  // namespace metrolux::test
