// Owen-scrambled 2D Sobol (math/sobol.h): the (0,2)-sequence's strata survive the scramble, and
// the scramble makes each point uniform.
#include "metrolux/math/sobol.h"
#include "metrolux/util/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace metrolux {
namespace {

// Every prefix of 2^k points (and every aligned block of 2^k) has exactly one point in each
// elementary interval of area 2^-k: each 1/2^a x 1/2^b box, a + b = k.
TEST(Sobol, ScrambledPrefixesFillEveryElementaryInterval) {
  Rng rng(7, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const std::array<uint32_t, 2> seeds{rng.next_u32(), rng.next_u32()};
    for (int k = 0; k <= 8; ++k) {
      const uint32_t n = 1u << k;
      for (uint32_t start : {0u, n, 5 * n}) {
        for (int a = 0; a <= k; ++a) {
          const int b = k - a;
          std::vector<int> hits(n, 0);
          for (uint32_t i = start; i < start + n; ++i) {
            const auto p = owen_sobol_2d(i, seeds);
            const auto cx = static_cast<uint32_t>(p[0] * float(1u << a)), cy = static_cast<uint32_t>(p[1] * float(1u << b));
            ++hits[(cy << a) | cx];
          }
          for (int h : hits) ASSERT_EQ(h, 1) << "k " << k << " a " << a << " start " << start;
        }
      }
    }
  }
}

// Over random seeds a point (here the first and the 37th) is uniform: the mean and the 16-bin
// histogram of each coordinate (chi-square, 15 degrees of freedom; the unscrambled sequence's
// first point is always 0 and fails at once), and the two coordinates uncorrelated.
TEST(Sobol, ScrambledPointsAreUniform) {
  constexpr int kTrials = 20000, kBins = 16;
  for (uint32_t index : {0u, 37u}) {
    Rng rng(11, index);
    std::vector<int> bins_x(kBins, 0), bins_y(kBins, 0);
    double sxy = 0;
    for (int t = 0; t < kTrials; ++t) {
      const auto p = owen_sobol_2d(index, {rng.next_u32(), rng.next_u32()});
      ++bins_x[static_cast<int>(p[0] * kBins)];
      ++bins_y[static_cast<int>(p[1] * kBins)];
      sxy += (p[0] - 0.5) * (p[1] - 0.5);
    }
    for (const auto& bins : {bins_x, bins_y}) {
      double chi2 = 0;
      const double e = double(kTrials) / kBins;
      for (int c : bins) chi2 += (c - e) * (c - e) / e;
      EXPECT_LT(chi2, 37.7) << "index " << index;  // p = 0.001 for 15 dof
    }
    // Correlation of the coordinates: sd 1 / sqrt(kTrials) = 0.007 of the 1/12 variance scale.
    EXPECT_LT(std::abs(sxy / kTrials * 12), 0.03) << "index " << index;
  }
}

TEST(Sobol, UnscrambledCoordinatesAreTheSequences) {
  // Dimension 0 is van der Corput (bit reversal), dimension 1 Sobol's second: 1/2, 3/4, 1/4, ...
  EXPECT_EQ(sobol_bits(1, 0), 0x80000000u);
  EXPECT_EQ(sobol_bits(2, 0), 0x40000000u);
  EXPECT_EQ(sobol_bits(3, 0), 0xc0000000u);
  EXPECT_EQ(sobol_bits(1, 1), 0x80000000u);
  EXPECT_EQ(sobol_bits(2, 1), 0xc0000000u);
  EXPECT_EQ(sobol_bits(3, 1), 0x40000000u);
}

}  // namespace
}  // namespace metrolux
