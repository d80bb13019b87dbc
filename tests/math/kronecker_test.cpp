// Kronecker sequences (math/kronecker.h): with a random Cranley-Patterson shift every point is
// uniform in [0,1)^D (chi-square over independent shifts, for early and late indices), and the
// points of one shift are stratified: far more even than independent points (a chi-square far
// below its degrees of freedom, which independent points do not reach).
#include "metrolux/math/kronecker.h"
#include "metrolux/util/rng.h"

#include "../material/stats.h"

#include <gtest/gtest.h>

#include <vector>

namespace metrolux {
namespace {

template <int D>
std::array<float, D> random_shift(Rng& rng) {
  std::array<float, D> s{};
  for (float& c : s) c = rng.uniform();
  return s;
}

// Cell of x in a grid of `cells` per axis.
template <int D>
int cell_of(const std::array<float, D>& x, int cells) {
  int c = 0;
  for (int j = 0; j < D; ++j) {
    EXPECT_GE(x[j], 0.0f);
    EXPECT_LT(x[j], 1.0f);
    c = c * cells + std::min(cells - 1, static_cast<int>(x[j] * static_cast<float>(cells)));
  }
  return c;
}

template <int D>
double chi2_of(const std::vector<int>& counts, double expected) {
  double chi2 = 0;
  for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  return chi2;
}

template <int D>
void expect_uniform_over_shifts(uint64_t index) {
  constexpr int kCells = D == 1 ? 64 : D == 2 ? 8 : 4;
  int bins = 1;
  for (int j = 0; j < D; ++j) bins *= kCells;
  constexpr int kTrials = 64'000;
  std::vector<int> counts(static_cast<size_t>(bins), 0);
  Rng rng(5, static_cast<uint64_t>(D) * 1000 + index);
  for (int t = 0; t < kTrials; ++t)
    ++counts[static_cast<size_t>(cell_of<D>(Kronecker<D>::point(index, random_shift<D>(rng)), kCells))];
  const double p = test::chi2_p_value(chi2_of<D>(counts, double(kTrials) / bins), bins - 1);
  SCOPED_TRACE(testing::Message() << "D = " << D << ", index " << index);
  EXPECT_GT(p, test::sidak(0.01, 12));
}

TEST(Kronecker, EveryPointIsUniformUnderARandomShift) {
  for (uint64_t index : {0ull, 1ull, 37ull, 1'000'003ull}) {
    expect_uniform_over_shifts<1>(index);
    expect_uniform_over_shifts<2>(index);
    expect_uniform_over_shifts<3>(index);
  }
}

// The first n points of one shift fill an n-cell grid far more evenly than independent points:
// for independent points the chi-square is ~ its dof (n - 1), for the sequence it must be a
// small fraction (measured: 0.3 in 3D, less in 1D and 2D; a sequence that repeated or clustered its points would fail).
template <int D>
void expect_stratified(int cells_per_axis) {
  int bins = 1;
  for (int j = 0; j < D; ++j) bins *= cells_per_axis;
  const int n = bins * 4;
  Rng rng(6, static_cast<uint64_t>(D));
  double worst = 0;
  for (int t = 0; t < 20; ++t) {
    const auto shift = random_shift<D>(rng);
    std::vector<int> counts(static_cast<size_t>(bins), 0);
    for (int i = 0; i < n; ++i)
      ++counts[static_cast<size_t>(cell_of<D>(Kronecker<D>::point(i, shift), cells_per_axis))];
    worst = std::max(worst, chi2_of<D>(counts, 4.0));
  }
  SCOPED_TRACE(testing::Message() << "D = " << D);
  printf("D = %d: worst chi-square %.1f of %d cells (independent points: ~%d)\n", D, worst, bins, bins - 1);
  EXPECT_LT(worst, 0.4 * (bins - 1));  // independent points: below this with p < 1e-5
}

TEST(Kronecker, PointsOfOneShiftAreStratified) {
  expect_stratified<1>(64);
  expect_stratified<2>(8);
  expect_stratified<3>(4);
}

}  // namespace
}  // namespace metrolux
