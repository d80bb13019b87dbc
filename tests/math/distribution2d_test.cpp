// Distribution2D (math/distribution2d.h): cell probabilities proportional to the weights, the
// sampled frequencies matching them (chi-square), zero cells never drawn, offsets uniform.
#include "metrolux/math/distribution2d.h"
#include "metrolux/util/rng.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

TEST(Distribution2D, PmfIsWeightOverTotal) {
  const std::vector<double> w = {1, 0, 2, 3, 0, 0, 4, 5};  // 4 x 2
  const Distribution2D d(4, 2, w);
  EXPECT_DOUBLE_EQ(d.total(), 15.0);
  double sum = 0;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      EXPECT_NEAR(d.pmf(x, y), w[size_t(y) * 4 + x] / 15.0, 1e-12);
      sum += d.pmf(x, y);
    }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_EQ(d.pmf(-1, 0), 0.0);
  EXPECT_EQ(d.pmf(4, 0), 0.0);
}

TEST(Distribution2D, FrequenciesMatchPmf) {
  const int nx = 5, ny = 3;
  std::vector<double> w(nx * ny);
  for (size_t i = 0; i < w.size(); ++i) w[i] = (i % 4 == 1) ? 0.0 : 1.0 + double(i % 7);
  const Distribution2D d(nx, ny, w);
  std::vector<double> count(w.size(), 0);
  Rng rng(7);
  const int n = 200000;
  double fx_sum = 0, fy_sum = 0;
  for (int k = 0; k < n; ++k) {
    const auto s = d.sample(rng.uniform_double(), rng.uniform_double());
    ASSERT_GE(s.fx, 0.0);
    ASSERT_LT(s.fx, 1.0);
    ASSERT_GE(s.fy, 0.0);
    ASSERT_LT(s.fy, 1.0);
    ASSERT_NEAR(s.pmf, d.pmf(s.x, s.y), 1e-12);
    count[size_t(s.y) * nx + s.x] += 1;
    fx_sum += s.fx;
    fy_sum += s.fy;
  }
  double chi2 = 0;
  int dof = -1;
  for (size_t i = 0; i < w.size(); ++i) {
    const double expected = n * d.pmf(int(i % nx), int(i / nx));
    if (expected == 0) {
      EXPECT_EQ(count[i], 0) << "zero-weight cell " << i << " was drawn";
      continue;
    }
    chi2 += (count[i] - expected) * (count[i] - expected) / expected;
    ++dof;
  }
  // dof = 10: P(chi2 > 35) < 1e-4.
  EXPECT_LT(chi2, 35.0) << "dof " << dof;
  EXPECT_NEAR(fx_sum / n, 0.5, 0.01);
  EXPECT_NEAR(fy_sum / n, 0.5, 0.01);
}

TEST(Distribution2D, AllZeroIsEmpty) {
  const Distribution2D d(2, 2, {0, 0, 0, 0});
  EXPECT_TRUE(d.empty());
  EXPECT_EQ(d.pmf(0, 0), 0.0);
}

}  // namespace
}  // namespace metrolux
