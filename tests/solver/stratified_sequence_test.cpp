// The stratified sequence of a chain's independent steps (solver/stratified_sequence.h,
// docs/DESIGN.md §6.6): a deterministic function of its seed, its streams independent, and a
// full block of a stream's draws stratified.
#include "metrolux/solver/stratified_sequence.h"

#include <gtest/gtest.h>

#include <vector>

namespace metrolux {
namespace {

TEST(StratifiedSequence, SameSeedSamePointsOtherSeedsAndStreamsOthers) {
  StratifiedSequence a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const auto pa = a.next<5>(StratifiedSequence::kConnection);
    EXPECT_EQ(pa, b.next<5>(StratifiedSequence::kConnection));
    EXPECT_NE(pa, c.next<5>(StratifiedSequence::kConnection));
  }
  // Streams are scrambled independently and count their own draws.
  StratifiedSequence d(42);
  EXPECT_NE(d.next<4>(StratifiedSequence::kUniform), d.next<4>(StratifiedSequence::kGathering));
  EXPECT_EQ(d.drawn(StratifiedSequence::kUniform), 1u);
  EXPECT_EQ(d.drawn(StratifiedSequence::kChoice), 0u);
}

// The sequence's own coordinate computation (reversed direction numbers, no double reversal for
// dimension 0) gives owen_sobol_double's value bit for bit.
TEST(StratifiedSequence, CoordinatesAreOwenSobolDoublesBitForBit) {
  uint32_t index = 1;
  for (int k = 0; k < 200000; ++k, index = index * 2654435761u + 12345u)
    for (int j = 0; j < kSobolDimensions; ++j) {
      const uint32_t seed = 0x9e3779b9u * static_cast<uint32_t>(k + 7 * j);
      ASSERT_EQ(StratifiedSequence::coordinate(index, j, seed), owen_sobol_double(index, j, seed))
          << "index " << index << ", dimension " << j;
    }
}

// The first block (2^17 draws) of a stream, in its shuffled order: 2^(17-k) points in every
// interval of width 2^-k of each coordinate, and in every elementary box 2^-a x 2^-(k-a) of the
// first two coordinates (u1: the source, u2: the point on it, for the uniform steps); and the
// shuffle is a bijection (no Sobol point drawn twice: the coordinates' 32-bit values distinct).
TEST(StratifiedSequence, AFullBlockOfDrawsFillsEveryStratum) {
  constexpr uint32_t n = StratifiedSequence::kBlock;
  constexpr int k = 12;
  for (uint64_t seed : {1ull, 123456789ull}) {
    StratifiedSequence seq(seed);
    std::vector<std::array<double, 4>> p;
    for (uint32_t i = 0; i < n; ++i) p.push_back(seq.next<4>(StratifiedSequence::kUniform));
    for (int j = 0; j < 4; ++j) {
      std::vector<int> hits(1u << k, 0);
      std::vector<uint8_t> seen(n, 0);
      for (const auto& x : p) {
        ++hits[static_cast<size_t>(x[j] * (1u << k))];
        seen[static_cast<size_t>(x[j] * n)] += 1;
      }
      for (int h : hits) ASSERT_EQ(h, 1 << (17 - k)) << "coordinate " << j;
      for (uint8_t c : seen) ASSERT_EQ(c, 1) << "coordinate " << j << ": a point drawn twice or one missing";
    }
    for (int a = 0; a <= k; ++a) {
      std::vector<int> hits(1u << k, 0);
      for (const auto& x : p)
        ++hits[(static_cast<uint32_t>(x[1] * double(1u << (k - a))) << a) |
               static_cast<uint32_t>(x[0] * double(1u << a))];
      for (int h : hits) ASSERT_EQ(h, 1 << (17 - k)) << "box 2^-" << a << " x 2^-" << k - a;
    }
  }
}

}  // namespace
}  // namespace metrolux
