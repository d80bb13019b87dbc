// The receiver-driven proposals (docs/DESIGN.md §6.5) on their own scene (tests/data/statue_room:
// a room of single-quad walls with the
// 5,030-triangle Beethoven bust of data/scenes, albedo 0.85, triangle areas over four
// orders of magnitude): at equal rays the default Metropolis iteration (local small steps,
// connections and gathering steps, docs/DESIGN.md §6.5) has much less noise than plain shooting
// on the bust, and the paper's chain does not (on this bust it has more). Noise without a
// reference, from independent seeds: E[(v1 - v2)^2] / 2 = Var(v) per side, summed over the
// bust's sides and divided by the squared mean (pooled over all runs), as in
// metropolis_vs_shooting_test.cpp. The full benchmark (`metrolux bench statue`, docs/RESULTS.md) measures
// the same against a long shooting run, per pixel, at equal time.
#include "solver_test_util.h"
#include "support/test_paths.h"

#include "metrolux/scene/load.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace metrolux::test {
namespace {

// The bust's relative rms noise of o's solution, pooled over `pairs` independent pairs of seeds
// from first_seed on: one pair's estimate is dominated by a few spikes of the chains, so a
// single pair decides a threshold by the luck of its seeds.
double bust_noise(const World& world, SolverOptions o, uint64_t first_seed, int pairs = 4) {
  double num = 0, den = 0;
  for (int pair = 0; pair < pairs; ++pair) {
    std::vector<double> runs[2];
    for (int k = 0; k < 2; ++k) {
      o.seed = first_seed + static_cast<uint64_t>(2 * pair + k);
      RadianceState st = solve(world, o);
      for (size_t s = 0; s < st.side_count(); ++s) runs[k].push_back(luminance(st.side(s).Ld));
    }
    for (size_t s = 0; s < runs[0].size(); ++s) {
      if (world.material(s / 2).name != "default") continue;  // the bust (a PLY: the default material)
      const double m = 0.5 * (runs[0][s] + runs[1][s]), d = runs[0][s] - runs[1][s];
      num += 0.5 * d * d;
      den += m * m;
    }
  }
  EXPECT_GT(den, 0);
  return std::sqrt(num / den);
}

TEST(StatueRoom, MetropolisHasFarLessNoiseThanShootingOnTheBust) {
  const std::string path = source_dir() + "/tests/data/statue_room/statue_room.json";
  ASSERT_TRUE(std::filesystem::exists(scene_path("beethoven/beethoven.ply"))) << "no data/scenes/beethoven";
  WorldOptions wo;
  wo.tessellation.target_patches = 12000;
  World world(load_scene(path), wo);
  SolverOptions o;
  o.rays = 500'000;
  o.threads = 2;
  o.method = SolverMethod::shooting;
  const double shooting = bust_noise(world, o, 1);
  o.method = SolverMethod::metropolis;
  const double metropolis = bust_noise(world, o, 1);
  SolverOptions paper = o;  // the paper's chain: box steps of edge 0.1, uniform large steps at 0.5
  paper.large_step_probability = 0.5;
  paper.local_small_steps = false;
  paper.connection_share = paper.gathering_share = 0;
  const double paper_noise = bust_noise(world, paper, 1);
  RecordProperty("bust_rel_rms_shooting", std::to_string(shooting));
  RecordProperty("bust_rel_rms_metropolis", std::to_string(metropolis));
  RecordProperty("bust_rel_rms_paper", std::to_string(paper_noise));
  // Per-side noise of the solution at equal rays, pooled over 4 pairs of seeds: the default
  // measured 0.43-0.54x shooting on four disjoint seed sets (1, 11, 21, 31), the paper's chain
  // 1.00-1.01x; one pair alone ranged 0.37-0.57x. (`metrolux bench statue` measures the issue's
  // figure, per pixel against a long shooting run, at equal time.)
  EXPECT_LT(metropolis, 0.65 * shooting) << "metropolis " << metropolis << " vs shooting " << shooting;
  EXPECT_GT(paper_noise, 0.8 * shooting) << "the paper's chain " << paper_noise << " vs shooting " << shooting
                                         << ": the test no longer tells the mechanisms apart";
}

}  // namespace
}  // namespace metrolux::test
