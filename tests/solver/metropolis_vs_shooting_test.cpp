// The paper's claim (§3, ALGORITHM.md §8): at equal rays, Metropolis has lower error than plain
// shooting on small, high-albedo patches far from the light — in `room`, the finely tessellated
// statue. The reference is the mean of long runs of both methods (so it favours neither).
#include "solver_test_util.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace metrolux::test {
namespace {

TEST(MetropolisVsShooting, LowerErrorOnSmallHighAlbedoPatchesAtEqualRays) {
  World world = make_world("room");
  ASSERT_GT(world.patch_count(), 15000u);
  // The small, high-albedo patches: albedo >= 0.7 and area in the smallest quarter.
  std::vector<float> areas;
  for (size_t p = 0; p < world.patch_count(); ++p) areas.push_back(world.patch(p).area);
  std::vector<float> sorted = areas;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 4, sorted.end());
  const float small = sorted[sorted.size() / 4];
  std::vector<size_t> target;
  for (size_t p = 0; p < world.patch_count(); ++p)
    if (areas[p] <= small && luminance(world.material(p).kd + world.material(p).ks) >= 0.7f) target.push_back(p);
  ASSERT_GT(target.size(), 1000u) << "room should contain a finely tessellated high-albedo statue";

  SolverOptions o;
  o.threads = 2;
  const long long rays = 500000;
  // Reference: both methods, 8x the rays each.
  std::vector<double> ref(2 * world.patch_count(), 0.0);
  o.rays = 8 * rays;
  for (SolverMethod m : {SolverMethod::metropolis, SolverMethod::shooting}) {
    o.method = m;
    o.seed = 99;
    auto v = side_luminance(solve(world, o));
    for (size_t s = 0; s < v.size(); ++s) ref[s] += 0.5 * v[s];
  }
  auto error = [&](SolverMethod m, uint64_t seed) {
    o.method = m;
    o.seed = seed;
    o.rays = rays;
    auto v = side_luminance(solve(world, o));
    double num = 0, den = 0;
    for (size_t p : target)
      for (bool front : {true, false}) {
        size_t s = side_index(p, front);
        if (ref[s] <= 0) continue;
        num += (v[s] - ref[s]) * (v[s] - ref[s]);
        den += ref[s] * ref[s];
      }
    return std::sqrt(num / den);
  };
  double e_metro = 0, e_shoot = 0;
  for (uint64_t seed : {1, 2}) {
    e_metro += error(SolverMethod::metropolis, seed);
    e_shoot += error(SolverMethod::shooting, seed);
  }
  RecordProperty("rel_rms_metropolis", std::to_string(e_metro / 2));
  RecordProperty("rel_rms_shooting", std::to_string(e_shoot / 2));
  EXPECT_LT(e_metro, 0.9 * e_shoot) << "relative rms error on " << target.size()
                                    << " statue patches: metropolis " << e_metro / 2 << ", shooting "
                                    << e_shoot / 2;
}

}  // namespace
}  // namespace metrolux::test
