// The receiver-driven techniques (solver/connection.h, docs/DESIGN.md §6.5) must have the
// densities in U they claim: then the mean of I/q over their draws (void draws count 0) is
// b = ∫ I du, the same as the mean of I over uniform points. On the Cornell box with its light
// and a made-up reflected radiance on every side (so that gathering rays find sources, and the
// receiver weights are not uniform) the three estimates agree within their standard errors;
// a density off by a constant factor, a wrong Jacobian (r², cos θ, A_i, P_j) or an inverse
// mapping that lands elsewhere would not.
#include "solver_test_util.h"

#include "metrolux/solver/basic_method.h"
#include "metrolux/solver/connection.h"
#include "metrolux/solver/metropolis_chain.h"

#include <gtest/gtest.h>

#include <cmath>

namespace metrolux::test {
namespace {

struct Estimate {
  double mean = 0, se = 0;
  long long reached = 0;  // draws that gave the transfer they aimed at
};

template <class Draw>
Estimate estimate(Draw draw, int n) {
  double s = 0, s2 = 0;
  Estimate e;
  for (int k = 0; k < n; ++k) {
    const double x = draw(e.reached);
    s += x;
    s2 += x * x;
  }
  e.mean = s / n;
  e.se = std::sqrt(std::max(0.0, s2 / n - e.mean * e.mean) / n);
  return e;
}

// uniform_share > 0: the receiver weights as the complement of the uniform steps (connection.h),
// a different receiver distribution whose densities must be exact as well.
void expect_mean_of_importance_over_density_is_b(double uniform_share) {
  const World world = make_world("cornell", 300);
  RadianceState state(world);
  for (size_t s = 0; s < state.side_count(); ++s)  // a smooth, non-uniform reflected radiance
    state.set_side(s, SideState{Rgb(0.2f + 0.1f * static_cast<float>(s % 7) / 7.0f), Rgb{0}});
  const BasicMethod basic(world, state);
  const ReceiverConnection conn(world, state, basic, 0.0, uniform_share);
  ASSERT_TRUE(conn.can_sample());
  const int n = 300000;
  Rng rng(5, 0);
  const Estimate uniform = estimate(
      [&](long long& reached) {
        const Transfer t = basic.map(uniform_point(rng));
        reached += t.valid;
        return t.valid ? static_cast<double>(t.importance) : 0.0;
      },
      n);
  auto technique = [&](bool gathering) {
    return estimate(
        [&](long long& reached) {
          UnitPoint u;
          uint32_t side = 0;
          ReceiverConnection::Numbers v{};
          for (double& x : v) x = rng.uniform_double();
          if (!(gathering ? conn.sample_gathering(v, u, side) : conn.sample(v, u, side))) return 0.0;
          const Transfer t = basic.map(u);
          if (!t.valid || t.side != side) return 0.0;
          ++reached;
          const double q = gathering ? conn.gathering_density(t) : conn.connection_density(t);
          EXPECT_GT(q, 0) << "a reached transfer must have a positive density";
          return q > 0 ? t.importance / q : 0.0;
        },
        n);
  };
  const Estimate connection = technique(false), gathering = technique(true);
  ASSERT_GT(uniform.mean, 0);
  EXPECT_GT(connection.reached, n / 20);
  EXPECT_GT(gathering.reached, n / 200);
  auto z = [](const Estimate& a, const Estimate& b) { return std::abs(a.mean - b.mean) / std::hypot(a.se, b.se); };
  EXPECT_LT(z(connection, uniform), 4.5) << "b by connections " << connection.mean << " ± " << connection.se
                                         << ", uniform " << uniform.mean << " ± " << uniform.se;
  EXPECT_LT(z(gathering, uniform), 4.5) << "b by gathering " << gathering.mean << " ± " << gathering.se << ", uniform "
                                        << uniform.mean << " ± " << uniform.se;
  // Sharp enough for an error of a few percent (gathering, uniform) or ~15% (connections, whose
  // I/q_c grows like 1/r² where a wall meets its neighbour) in a density to show.
  EXPECT_LT(connection.se, 0.04 * uniform.mean);
  EXPECT_LT(gathering.se, 0.012 * uniform.mean);
  EXPECT_LT(uniform.se, 0.012 * uniform.mean);
  const std::string tag = uniform_share > 0 ? "_complement" : "";
  ::testing::Test::RecordProperty("b_uniform" + tag, std::to_string(uniform.mean));
  ::testing::Test::RecordProperty("b_connection" + tag, std::to_string(connection.mean));
  ::testing::Test::RecordProperty("b_gathering" + tag, std::to_string(gathering.mean));
}

TEST(ReceiverConnection, MeanOfImportanceOverDensityIsBForEveryTechnique) {
  expect_mean_of_importance_over_density_is_b(0.0);
}

TEST(ReceiverConnection, MeanOfImportanceOverDensityIsBWithComplementWeights) {
  expect_mean_of_importance_over_density_is_b(0.6);
}

}  // namespace
}  // namespace metrolux::test
