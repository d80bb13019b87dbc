// Distribution1D: sample() gives the item whose CDF interval holds u (never a zero-weight item,
// also exactly on interval starts and at the ends), the rescaled u stays in [0,1), and sampled
// frequencies match the weights (chi-square). The u include the guide table's own k/G, where an
// off-by-one in its build would show.
#include "metrolux/math/distribution.h"
#include "metrolux/util/rng.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace metrolux {
namespace {

// Reference: the i with cdf[i] <= u < cdf[i+1] by binary search, never a zero-weight item.
size_t reference_sample(const Distribution1D& d, double u) {
  std::vector<double> cdf(d.size() + 1);
  for (size_t i = 0; i <= d.size(); ++i) cdf[i] = i < d.size() ? d.cdf(i) : 1.0;
  size_t i = static_cast<size_t>(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
  i = std::min(i == 0 ? 0 : i - 1, d.size() - 1);
  while (d.pmf(i) <= 0 && i > 0) --i;
  while (d.pmf(i) <= 0 && i + 1 < d.size()) ++i;
  return i;
}

std::vector<double> random_weights(Rng& rng, size_t n, double zero_fraction) {
  std::vector<double> w(n);
  for (double& x : w) x = rng.uniform() < zero_fraction ? 0.0 : std::pow(rng.uniform_double(), 4.0) * 100.0;
  return w;
}

TEST(Distribution1D, SampleIsTheIntervalHoldingU) {
  Rng rng(3, 4);
  for (size_t n : {1u, 2u, 7u, 100u, 4097u}) {
    for (double zeros : {0.0, 0.3, 0.9}) {
      std::vector<double> w = random_weights(rng, n, zeros);
      w[rng.uniform_int(static_cast<uint32_t>(n))] = 1.0;  // at least one item carries weight
      Distribution1D d(w);
      std::vector<double> us = {0.0, std::nextafter(1.0, 0.0), 0.5};
      for (size_t i = 0; i < n; ++i) us.push_back(d.cdf(i));    // exactly on interval starts
      for (int k = 0; k < 8192; ++k) us.push_back(k / 8192.0);  // exactly on the guide table's k/G
      for (int k = 0; k < 20000; ++k) us.push_back(rng.uniform_double());
      for (double u : us) {
        double r = -1;
        const size_t got = d.sample(u, &r);
        ASSERT_EQ(got, reference_sample(d, u)) << "n " << n << " u " << u;
        ASSERT_GT(d.pmf(got), 0.0);
        ASSERT_GE(r, 0.0);
        ASSERT_LT(r, 1.0);
      }
    }
  }
}

TEST(Distribution1D, FrequenciesMatchWeights) {
  Rng rng(9, 1);
  std::vector<double> w = random_weights(rng, 40, 0.2);
  w[0] = 5;
  Distribution1D d(w);
  const int samples = 400000;
  std::vector<int> count(w.size(), 0);
  for (int k = 0; k < samples; ++k) ++count[d.sample(rng.uniform_double())];
  double chi2 = 0;
  int dof = -1;
  for (size_t i = 0; i < w.size(); ++i) {
    double expected = d.pmf(i) * samples;
    if (expected == 0) {
      EXPECT_EQ(count[i], 0) << "a zero-weight item was sampled";
      continue;
    }
    chi2 += (count[i] - expected) * (count[i] - expected) / expected;
    ++dof;
  }
  // Wilson-Hilferty: chi2/dof above 1 + 3.1*sqrt(2/(9 dof))-ish is p < 0.001; a generous bound.
  EXPECT_LT(chi2, dof + 5.0 * std::sqrt(2.0 * dof)) << "dof " << dof;
}

}  // namespace
}  // namespace metrolux
