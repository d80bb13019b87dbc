// WeightDistribution (math/weight_distribution.h): the choice between the flat CDF and the tree,
// and that each form answers exactly as the structure it wraps (Distribution1D, WeightTree) does
// from the same weights, including across switches of form.
#include "metrolux/math/weight_distribution.h"
#include "metrolux/util/rng.h"

#include <gtest/gtest.h>

#include <vector>

namespace metrolux {
namespace {

using Dist = WeightDistribution<UnitMultiplier>;

TEST(WeightDistribution, ChoosesTheTreeOnlyForManyItemsAndFewChanges) {
  EXPECT_FALSE(Dist::use_tree(Dist::kTreeMinItems - 1, 0));
  EXPECT_TRUE(Dist::use_tree(Dist::kTreeMinItems, 0));
  EXPECT_TRUE(Dist::use_tree(4 * Dist::kTreeMinItems, Dist::kTreeMinItems / Dist::kTreeChangedFraction));
  EXPECT_FALSE(Dist::use_tree(4 * Dist::kTreeMinItems, 4 * Dist::kTreeMinItems / Dist::kTreeChangedFraction));
  EXPECT_FALSE(Dist::use_tree(4 * Dist::kTreeMinItems, 4 * Dist::kTreeMinItems));
}

std::vector<double> random_weights(Rng& rng, size_t n) {
  std::vector<double> w(n, 0.0);
  for (double& x : w)
    if (rng.uniform_double() > 0.3) x = rng.uniform_double() * 5.0;
  return w;
}

void fill_flat(Dist& d, const std::vector<double>& w) {
  const std::span<double> out = d.begin_flat(w.size());
  for (size_t i = 0; i < w.size(); ++i) out[i] = w[i];
  d.end_flat();
}

TEST(WeightDistribution, FlatFormIsTheFlatCdfBitForBit) {
  Rng rng(3, 0);
  const std::vector<double> w = random_weights(rng, 1000);
  const Distribution1D ref(w);
  Dist d;
  fill_flat(d, w);
  ASSERT_FALSE(d.is_tree());
  EXPECT_EQ(d.total(), ref.total());
  for (size_t i = 0; i < w.size(); ++i) {
    EXPECT_EQ(d.pmf(i), ref.pmf(i));
    EXPECT_EQ(d.cdf(i), ref.cdf(i));
  }
  std::vector<double> u(Dist::kMany), ur(Dist::kMany);
  std::vector<size_t> out(Dist::kMany);
  for (double& x : u) x = rng.uniform_double();
  d.sample_many(u.data(), u.size(), out.data(), ur.data());
  for (size_t j = 0; j < u.size(); ++j) {
    double r = 0;
    EXPECT_EQ(out[j], ref.sample(u[j], &r));
    EXPECT_EQ(ur[j], r);
    EXPECT_EQ(d.sample(u[j]), out[j]);
  }
}

TEST(WeightDistribution, TreeFormIsTheTreeAndSwitchesRebuildIt) {
  Rng rng(5, 0);
  const size_t n = 3000;
  const std::vector<double> w = random_weights(rng, n);
  WeightTree<UnitMultiplier> ref;
  ref.reset(n);
  for (size_t i = 0; i < n; ++i) ref.set_columns(i, {static_cast<float>(w[i]), 0.0f, 0.0f});
  ref.rebuild();

  Dist d;
  fill_flat(d, w);              // flat first
  auto& tree = d.begin_tree();  // then the tree: new, to be filled from every item
  EXPECT_TRUE(d.tree_is_new());
  tree.reset(n);
  for (size_t i = 0; i < n; ++i) tree.set_columns(i, {static_cast<float>(w[i]), 0.0f, 0.0f});
  tree.rebuild();
  ASSERT_TRUE(d.is_tree());
  d.begin_tree();  // a second tree build keeps it
  EXPECT_FALSE(d.tree_is_new());
  EXPECT_EQ(d.total(), ref.total());
  for (size_t i = 0; i < n; i += 7) {
    EXPECT_EQ(d.pmf(i), ref.pmf(i));
    EXPECT_EQ(d.cdf(i), ref.cdf(i));
  }
  for (int j = 0; j < 200; ++j) {
    const double u = rng.uniform_double();
    double r1 = 0, r2 = 0;
    EXPECT_EQ(d.sample(u, &r1), ref.sample(u, &r2));
    EXPECT_EQ(r1, r2);
  }
  // Back to flat: the tree's storage is freed, and the flat answers are the CDF's again.
  fill_flat(d, w);
  EXPECT_FALSE(d.is_tree());
  const Distribution1D flat(w);
  EXPECT_EQ(d.bytes_per_item(), flat.bytes_per_item());
  EXPECT_EQ(d.pmf(10), flat.pmf(10));
  d.begin_tree();
  EXPECT_TRUE(d.tree_is_new());
}

}  // namespace
}  // namespace metrolux
