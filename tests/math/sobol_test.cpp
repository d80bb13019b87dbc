// Owen-scrambled 2D Sobol (math/sobol.h): the (0,2)-sequence's strata survive the scramble, and
// the scramble makes each point uniform.
#include "metrolux/math/sobol.h"
#include "metrolux/util/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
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
            const auto cx = static_cast<uint32_t>(p[0] * float(1u << a)),
                       cy = static_cast<uint32_t>(p[1] * float(1u << b));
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

// Dimension 1 by the Joe-Kuo table is Pascal's matrix mod 2 (v_k = v_{k-1} ^ v_{k-1} >> 1), as
// the sequence was defined before the table; the further dimensions' first points.
TEST(Sobol, DirectionNumbersAreJoeKuos) {
  uint32_t v = 1u << 31;
  for (int k = 0; k < 32; ++k, v ^= v >> 1) EXPECT_EQ(sobol_bits(1u << k, 1), v) << "bit " << k;
  for (int j = 0; j < kSobolDimensions; ++j) {
    EXPECT_EQ(sobol_bits(0, j), 0u);
    EXPECT_EQ(sobol_bits(1, j), 0x80000000u) << "dimension " << j;
  }
  // Index 2: m_2 / 4 with m_2 = 3, 3, 3, 1, 1 for dimensions 1-5 (dimension 0: 1/4).
  const uint32_t index2[kSobolDimensions] = {0x40000000u, 0xc0000000u, 0xc0000000u,
                                             0xc0000000u, 0x40000000u, 0x40000000u};
  for (int j = 0; j < kSobolDimensions; ++j) EXPECT_EQ(sobol_bits(2, j), index2[j]) << "dimension " << j;
}

// The byte tables give C_j * bits(i) as its definition does, the XOR of the direction numbers of
// the set bits of i, for indices using all four bytes.
TEST(Sobol, ByteTablesAreTheGeneratorMatrix) {
  uint64_t x = 12345;
  for (int n = 0; n < 20000; ++n) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    const uint32_t i = static_cast<uint32_t>(x >> 32) >> (n % 32);
    for (int j = 1; j < kSobolDimensions; ++j) {
      uint32_t r = 0;
      for (int k = 0; k < 32; ++k)
        if ((i >> k) & 1u) r ^= sobol_detail::kDirections[j - 1][k];
      ASSERT_EQ(sobol_bits(i, j), r) << "index " << i << ", dimension " << j;
    }
  }
}

// The t-value of the first D dimensions, t = sum of (degree - 1) of their polynomials: every
// aligned block of 2^k scrambled points has exactly 2^t points in every elementary box of volume
// 2^(t-k) (each coordinate split into 2^a_j strata, sum a_j = k - t). Checked for D = 4 (t = 3)
// and D = 5 (t = 5) with the double-precision coordinates the solver uses; each single
// coordinate (t = 0) too.
TEST(Sobol, ScrambledBlocksAreNetsInFourAndFiveDimensions) {
  Rng rng(9, 2);
  auto check = [&](int dims, int t, int k, const std::vector<uint32_t>& seeds, uint32_t start) {
    const uint32_t n = 1u << k;
    const int levels = k - t;
    // Every composition a_0 + ... + a_{dims-1} = levels.
    std::vector<int> a(static_cast<size_t>(dims), 0);
    std::function<void(int, int)> each = [&](int j, int left) {
      if (j == dims - 1) {
        a[static_cast<size_t>(j)] = left;
        std::vector<int> hits(1u << levels, 0);
        for (uint32_t i = start; i < start + n; ++i) {
          uint32_t cell = 0;
          for (int d = 0; d < dims; ++d) {
            const double x = owen_sobol_double(i, d, seeds[static_cast<size_t>(d)]);
            ASSERT_TRUE(x >= 0 && x < 1);
            cell = (cell << a[static_cast<size_t>(d)]) |
                   static_cast<uint32_t>(x * double(1u << a[static_cast<size_t>(d)]));
          }
          ++hits[cell];
        }
        for (int h : hits) ASSERT_EQ(h, 1 << t) << dims << "D, k " << k << ", start " << start;
        return;
      }
      for (int v = 0; v <= left; ++v) {
        a[static_cast<size_t>(j)] = v;
        each(j + 1, left - v);
      }
    };
    each(0, levels);
  };
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<uint32_t> seeds;
    for (int d = 0; d < kSobolDimensions; ++d) seeds.push_back(rng.next_u32());
    for (int k = 5; k <= 10; ++k)
      for (uint32_t start : {0u, 3u << k}) {
        check(4, 3, k, seeds, start);
        check(5, 5, k, seeds, start);
        for (int d = 0; d < kSobolDimensions; ++d) check(1, 0, k, {seeds[static_cast<size_t>(d)]}, start);
      }
  }
}

// Over seeds, owen_sobol_double is uniform in every dimension (16-bin chi-square), down to its
// lowest bits (the mean of the fraction below 2^-32, which the hash fills).
TEST(Sobol, DoubleCoordinatesAreUniformInEveryDimension) {
  constexpr int kTrials = 20000, kBins = 16;
  for (int d = 0; d < kSobolDimensions; ++d)
    for (uint32_t index : {0u, 5u, 1000u}) {
      Rng rng(13, static_cast<uint64_t>(d) * 4096 + index);
      std::vector<int> bins(kBins, 0);
      double low = 0;
      for (int t = 0; t < kTrials; ++t) {
        const double x = owen_sobol_double(index, d, rng.next_u32());
        ++bins[static_cast<int>(x * kBins)];
        const double scaled = x * 0x1p32;
        low += scaled - std::floor(scaled);
      }
      double chi2 = 0;
      const double e = double(kTrials) / kBins;
      for (int c : bins) chi2 += (c - e) * (c - e) / e;
      EXPECT_LT(chi2, 37.7) << "dimension " << d << " index " << index;                   // p = 0.001 for 15 dof
      EXPECT_NEAR(low / kTrials, 0.5, 0.012) << "dimension " << d << " index " << index;  // sd 0.002
    }
}

}  // namespace
}  // namespace metrolux
