// The paper's claim (§3; docs/DESIGN.md §11.2): at equal rays, Metropolis iteration has lower error
// than plain shooting on small, high-albedo patches far from the light — in `room`, the statue
// of 20480 patches of albedo 0.8. Both estimators are consistent (furnace and reference tests),
// so their error at a budget is their noise; it is measured without a reference, from two
// independent seeds per method: E[(v1 - v2)^2] / 2 = Var(v) per patch side, summed over the
// statue and divided by the squared mean (pooled over all runs) — a relative rms error.
#include "solver_test_util.h"

#include <gtest/gtest.h>

namespace metrolux::test {
namespace {

struct NoiseResult {
  double metropolis = 0, shooting = 0;  // relative rms error on the statue
};

NoiseResult statue_noise(const World& world, SolverOptions o) {
  std::vector<double> runs[2][2];
  for (int m = 0; m < 2; ++m)
    for (int k = 0; k < 2; ++k) {
      o.method = m == 0 ? SolverMethod::metropolis : SolverMethod::shooting;
      o.seed = 1 + k;
      RadianceState st = solve(world, o);
      for (size_t s = 0; s < st.side_count(); ++s) runs[m][k].push_back(luminance(st.side(s).Ld));
    }
  double den = 0, num[2] = {0, 0};
  size_t statue_sides = 0;
  for (size_t s = 0; s < runs[0][0].size(); ++s) {
    if (world.material(s / 2).name != "statue") continue;
    ++statue_sides;
    double mean = (runs[0][0][s] + runs[0][1][s] + runs[1][0][s] + runs[1][1][s]) / 4;
    den += mean * mean;
    for (int m = 0; m < 2; ++m) {
      double d = runs[m][0][s] - runs[m][1][s];
      num[m] += 0.5 * d * d;
    }
  }
  EXPECT_GT(statue_sides, 30000u);
  EXPECT_GT(den, 0);
  return {std::sqrt(num[0] / den), std::sqrt(num[1] / den)};
}

TEST(MetropolisVsShooting, LowerNoiseOnTheStatueAtEqualRays) {
  World world = make_world("room");
  SolverOptions o;
  o.rays = 1'000'000;
  o.threads = 2;
  // The paper's parameters: small steps of edge 0.1, large steps with probability 0.5.
  NoiseResult paper = statue_noise(world, o);
  RecordProperty("statue_rel_rms_metropolis", std::to_string(paper.metropolis));
  RecordProperty("statue_rel_rms_shooting", std::to_string(paper.shooting));
  EXPECT_LT(paper.metropolis, 0.95 * paper.shooting)
      << "metropolis " << paper.metropolis << " vs shooting " << paper.shooting;
  // Smaller steps stay on the statue more often: the gain grows.
  o.small_step_size = 0.02;
  NoiseResult fine = statue_noise(world, o);
  EXPECT_LT(fine.metropolis, 0.8 * fine.shooting)
      << "metropolis " << fine.metropolis << " vs shooting " << fine.shooting;
}

}  // namespace
}  // namespace metrolux::test
