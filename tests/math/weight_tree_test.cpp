// WeightTree (math/weight_tree.h): the weights m_i (k · c_i) with per-item columns, global
// coefficients and a multiplier; sampled through its three levels, updated per item. Checked against the
// weights written out by hand: pmf and cdf, the interval sample() gives each u, sampling
// frequencies by chi-square (before and after updates, new coefficients and a new multiplier),
// and that an emptied item or subtree is never sampled.
#include "metrolux/math/weight_tree.h"
#include "metrolux/util/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace metrolux {
namespace {

// m_i = 1 + (i % 3) / 2: a non-trivial multiplier.
struct ThirdsMultiplier {
  double scale = 0.5;
  double operator()(size_t i) const { return 1.0 + scale * static_cast<double>(i % 3); }
};
using Tree = WeightTree<ThirdsMultiplier>;

// The weight written out: m_i max(0, k · c_i).
double expected_weight(const Tree& t, size_t i, const std::array<double, 3>& k) {
  const auto& c = t.columns(i);
  const double w = k[0] * c[0] + k[1] * c[1] + k[2] * c[2];
  return w > 0 ? t.multiplier()(i) * w : 0.0;
}

// Random columns, about a third of the items all zero, some with only one column set.
Tree random_tree(Rng& rng, size_t n, ThirdsMultiplier m = {}) {
  Tree t;
  t.reset(n, m);
  for (size_t i = 0; i < n; ++i) {
    const double r = rng.uniform_double();
    if (r < 0.35) continue;
    Tree::Columns c{0, 0, 0};
    c[0] = r < 0.45 ? 2.0f * rng.uniform() : 0.0f;
    c[1] = rng.uniform();
    c[2] = r < 0.7 ? rng.uniform() * 3.0f : 0.0f;
    t.set_columns(i, c);
  }
  t.rebuild();
  return t;
}

// Chi-square of `samples` draws against pmf; zero-weight items must never come up.
void expect_frequencies_match(const Tree& t, Rng& rng, int samples, const char* what) {
  std::vector<int> count(t.size(), 0);
  for (int s = 0; s < samples; ++s) {
    const size_t i = t.sample(rng.uniform_double());
    ASSERT_LT(i, t.size());
    ++count[i];
  }
  double chi2 = 0;
  int dof = -1;
  for (size_t i = 0; i < t.size(); ++i) {
    const double expected = t.pmf(i) * samples;
    if (expected == 0) {
      EXPECT_EQ(count[i], 0) << what << ": zero-weight item " << i << " was sampled";
      continue;
    }
    chi2 += (count[i] - expected) * (count[i] - expected) / expected;
    ++dof;
  }
  // Mean dof, sd sqrt(2 dof): five standard deviations is p < 1e-6 (can fail, never by chance).
  EXPECT_LT(chi2, dof + 5.0 * std::sqrt(2.0 * dof)) << what << ", dof " << dof;
}

TEST(WeightTree, PmfCdfAndTotalAreTheWeightsWrittenOut) {
  Rng rng(3, 0);
  for (size_t n : {size_t{1}, size_t{7}, size_t{8}, size_t{9}, size_t{100}, size_t{1000}}) {
    Tree t = random_tree(rng, n);
    const std::array<double, 3> k = {0.7, 2.5, 0.3};
    t.set_coefficients(k[0], k[1], k[2]);
    double total = 0;
    for (size_t i = 0; i < n; ++i) total += expected_weight(t, i, k);
    if (!(total > 0)) continue;
    EXPECT_NEAR(t.total(), total, 1e-12 * total) << n;
    double cdf = 0;
    for (size_t i = 0; i < n; ++i) {
      EXPECT_NEAR(t.cdf(i), cdf, 1e-12) << "n " << n << " item " << i;
      const double p = expected_weight(t, i, k) / total;
      EXPECT_NEAR(t.pmf(i), p, 1e-12) << "n " << n << " item " << i;
      cdf += p;
    }
    EXPECT_EQ(t.cdf(n), 1.0);
  }
}

// The columns are stored as bfloat16: within half a unit of the 8th significant bit of what was
// given (relative 2^-8), zero exactly zero, and a stored value stores again to itself.
TEST(WeightTree, StoredColumnsAreTheGivenOnesRoundedTo8SignificantBits) {
  Rng rng(8, 0);
  Tree t;
  t.reset(1);
  for (int k = 0; k < 10000; ++k) {
    const float x = std::ldexp(rng.uniform() + 0.5f, static_cast<int>(rng.uniform() * 200) - 100);
    t.update(0, {x, 0.0f, x * 3.0f});
    const auto c = t.columns(0);
    ASSERT_LE(std::abs(c[0] - x), x * (1.0f / 256.0f)) << x;
    ASSERT_EQ(c[1], 0.0f);
    t.update(0, c);
    ASSERT_EQ(t.columns(0)[0], c[0]);
    ASSERT_EQ(t.columns(0)[2], c[2]);
  }
}

// sample(u) is the item whose interval [cdf, cdf + pmf) holds u, and u rescaled is its place in
// the interval (what the solver's carry-over and inverse mappings rely on).
TEST(WeightTree, SampleIsTheIntervalHoldingUAndRescalesU) {
  Rng rng(4, 0);
  Tree t = random_tree(rng, 333);
  t.set_coefficients(1.0, 0.5, 2.0);
  for (int s = 0; s < 20000; ++s) {
    const double u = rng.uniform_double();
    double r = -1;
    const size_t i = t.sample(u, &r);
    ASSERT_GT(t.pmf(i), 0.0);
    ASSERT_LE(t.cdf(i), u + 1e-12);
    ASSERT_GT(t.cdf(i) + t.pmf(i), u - 1e-12);
    ASSERT_GE(r, 0.0);
    ASSERT_LT(r, 1.0);
    EXPECT_NEAR(t.cdf(i) + r * t.pmf(i), u, 1e-9);
    // The point of the interval maps back to the item (carry-over: same source).
    const double v = t.cdf(i) + 0.5 * t.pmf(i);
    EXPECT_EQ(t.sample(v), i);
  }
  // sample_many is sample, point by point, bit for bit.
  std::vector<double> u(Tree::kMany), r(Tree::kMany);
  std::vector<size_t> out(Tree::kMany);
  for (int round = 0; round < 50; ++round) {
    for (double& x : u) x = rng.uniform_double();
    const size_t n = 1 + static_cast<size_t>(round) % Tree::kMany;
    t.sample_many(u.data(), n, out.data(), r.data());
    for (size_t j = 0; j < n; ++j) {
      double rj = -1;
      ASSERT_EQ(out[j], t.sample(u[j], &rj));
      ASSERT_EQ(r[j], rj);
    }
  }
}

TEST(WeightTree, FrequenciesMatchTheWeightsBeforeAndAfterUpdates) {
  Rng rng(5, 0);
  Tree t = random_tree(rng, 150);  // three blocks of 64
  t.set_coefficients(1.0, 1.0, 1.0);
  expect_frequencies_match(t, rng, 300000, "built");
  // Point updates: some items grow, some are emptied, some emptied ones get weight.
  for (size_t i = 0; i < t.size(); i += 3) t.update(i, {0, 0, 0});
  for (size_t i = 1; i < t.size(); i += 5) t.update(i, {0.0f, 4.0f * rng.uniform(), 0.5f});
  for (size_t i = 64; i < 128; ++i) t.update(i, {0, 0, 0});  // a whole block emptied
  t.update(59, {3, 0, 0});
  t.refresh();
  expect_frequencies_match(t, rng, 300000, "updated");
  // New coefficients change every weight at once; column 0 switched off.
  t.set_coefficients(0.0, 3.0, 0.25);
  expect_frequencies_match(t, rng, 300000, "new coefficients");
  // A new multiplier.
  t.set_multiplier(ThirdsMultiplier{4.0});
  expect_frequencies_match(t, rng, 300000, "new multiplier");
}

// Updating items one by one gives the tree a fresh build from the same columns gives: the nodes
// are recomputed from their children, never adjusted by differences, so nothing drifts.
TEST(WeightTree, UpdatesLeaveTheTreeAFreshBuildGives) {
  Rng rng(6, 0);
  Tree t = random_tree(rng, 500);
  t.set_coefficients(1.0, 0.5, 2.0);
  for (int round = 0; round < 2000; ++round) {
    const size_t i = static_cast<size_t>(rng.uniform_double() * 500);
    const bool empty = rng.uniform() < 0.4;
    t.update(
        i, empty ? Tree::Columns{0, 0, 0} : Tree::Columns{rng.uniform(), rng.uniform() * 1e3f, rng.uniform() * 1e-3f});
  }
  t.refresh();
  Tree fresh;
  fresh.reset(500);
  for (size_t i = 0; i < 500; ++i) fresh.set_columns(i, t.columns(i));
  fresh.rebuild();
  fresh.set_coefficients(1.0, 0.5, 2.0);
  EXPECT_EQ(t.total(), fresh.total());
  for (size_t i = 0; i < 500; ++i) {
    EXPECT_EQ(t.cdf(i), fresh.cdf(i)) << i;
    EXPECT_EQ(t.pmf(i), fresh.pmf(i)) << i;
  }
  // Everything emptied: exactly empty.
  for (size_t i = 0; i < 500; ++i) t.update(i, {0, 0, 0});
  t.refresh();
  EXPECT_TRUE(t.empty());
  EXPECT_EQ(t.total(), 0.0);
  // One item left: always that one, whatever u.
  t.update(417, {0, 0, 1});
  t.refresh();
  for (double u : {0.0, 1e-300, 0.25, 0.5, std::nextafter(1.0, 0.0)}) EXPECT_EQ(t.sample(u), 417u) << u;
}

}  // namespace
}  // namespace metrolux
