// Chi-square goodness of fit of Brdfs::sample against Brdfs::pdf (docs/DESIGN.md §11.1; after pbrt's bsdfs_test,
// Mitsuba's chi2 with odd resolutions). Directions of H+ are binned on a (cos theta, phi) grid;
// the expected count of a bin is N times the pdf integrated over it (adaptive quadrature in
// dcos dphi = dw, absolute error ~1e-7 per bin, i.e. ~0.1
// count, or 1e-4 relative: float pdfs of narrow lobes are noisy at ~1e-5); rejected samples (lobe samples below the
// horizon) are their own bin with the expected count N (1 - ∫_{H+} pdf). Bins expected below 5 are pooled.
#include "metrolux/material/brdf.h"
#include "metrolux/util/rng.h"
#include "stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <tuple>
#include <vector>

namespace metrolux {
namespace {

constexpr int kCosBins = 21, kPhiBins = 41;  // odd: the lobe at phi = pi sits in a bin centre
constexpr long kSamples = 1000000;
constexpr double kTwoPi = 2 * std::numbers::pi;

struct Chi2Result {
  double chi2 = 0, p_value = 0;
  int dof = 0;
  long rejected = 0;
  double expected_rejected = 0;
};

// Samples with `sampler`, compares with the density of `density` (the same Brdfs for a real
// test; a perturbed one to show the test has power).
Chi2Result run_chi2(const Brdfs& sampler, const Brdfs& density, uint32_t mat, Vec3 wi, uint64_t seed) {
  std::vector<double> observed(kCosBins * kPhiBins + 1, 0.0), expected(observed.size(), 0.0);
  Rng rng(seed, 7);
  Chi2Result r;
  for (long i = 0; i < kSamples; ++i) {
    Brdfs::Sample s;
    float us = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
    if (!sampler.sample(mat, wi, us, u1, u2, s)) {
      observed.back() += 1;
      continue;
    }
    double phi = std::atan2(double(s.wo.y), double(s.wo.x));
    if (phi < 0) phi += kTwoPi;
    int ci = std::min(int(s.wo.z * kCosBins), kCosBins - 1);
    int pi = std::min(int(phi / kTwoPi * kPhiBins), kPhiBins - 1);
    observed[ci * kPhiBins + pi] += 1;
  }
  r.rejected = static_cast<long>(observed.back());

  auto pdf_at = [&](double cos_theta, double phi) {
    double sin_theta = std::sqrt(std::max(0.0, 1 - cos_theta * cos_theta));
    Vec3 wo{float(sin_theta * std::cos(phi)), float(sin_theta * std::sin(phi)), float(cos_theta)};
    return double(density.pdf(mat, wi, wo));
  };
  double total = 0;
  for (int ci = 0; ci < kCosBins; ++ci) {
    double c0 = double(ci) / kCosBins, c1 = double(ci + 1) / kCosBins;
    for (int pj = 0; pj < kPhiBins; ++pj) {
      double p0 = kTwoPi * pj / kPhiBins, p1 = kTwoPi * (pj + 1) / kPhiBins;
      double prob = metrolux::test::adaptive_simpson(
          [&](double c) {
            return metrolux::test::adaptive_simpson([&](double p) { return pdf_at(c, p); }, p0, p1, 1e-6, 1e-5, 2);
          },
          c0, c1, 1e-7, 1e-5, 2);
      expected[ci * kPhiBins + pj] = prob * kSamples;
      total += prob;
    }
  }
  expected.back() = std::max(0.0, 1.0 - total) * kSamples;
  r.expected_rejected = expected.back();

  // Pool cells expected below 5; a pool still below 5 joins the smallest regular cell.
  std::vector<std::pair<double, double>> cells;  // (expected, observed)
  double pool_e = 0, pool_o = 0;
  for (size_t k = 0; k < observed.size(); ++k) {
    if (expected[k] < 5) {
      pool_e += expected[k];
      pool_o += observed[k];
    } else {
      cells.emplace_back(expected[k], observed[k]);
    }
  }
  if (pool_e >= 5 || cells.empty()) {
    cells.emplace_back(pool_e, pool_o);
  } else {
    auto smallest = std::min_element(cells.begin(), cells.end());
    smallest->first += pool_e;
    smallest->second += pool_o;
  }
  for (auto [e, o] : cells) r.chi2 += e > 0 ? (o - e) * (o - e) / e : (o > 0 ? 1e30 : 0.0);
  r.dof = static_cast<int>(cells.size()) - 1;
  r.p_value = metrolux::test::chi2_p_value(r.chi2, r.dof);
  return r;
}

std::vector<Material> mixes(float exponent) {
  std::vector<Material> m(3);
  m[0].kd = Rgb(0.5f), m[0].ks = Rgb(0.5f);                          // even mix
  m[1].kd = Rgb(0.0f), m[1].ks = Rgb(0.9f);                          // pure glossy
  m[2].kd = Rgb(0.6f, 0.2f, 0.1f), m[2].ks = Rgb(0.1f, 0.3f, 0.4f);  // coloured
  for (auto& x : m) x.exponent = exponent;
  return m;
}

Vec3 incident(double degrees) {
  double t = degrees * std::numbers::pi / 180;
  return {float(std::sin(t)), 0.0f, float(std::cos(t))};
}

const float kExponents[] = {1, 10, 100, 1000};
const double kAngles[] = {0, 45, 80};
constexpr int kCases = 4 * 3 * 3;
const double kAlpha = metrolux::test::sidak(0.01, kCases);

class BrdfChi2 : public ::testing::TestWithParam<std::tuple<float, double>> {};

TEST_P(BrdfChi2, SampleMatchesPdf) {
  auto [exponent, angle] = GetParam();
  Brdfs brdfs(mixes(exponent));
  Vec3 wi = incident(angle);
  for (uint32_t mat = 0; mat < 3; ++mat) {
    Chi2Result r = run_chi2(brdfs, brdfs, mat, wi, 1000 * mat + uint64_t(exponent) + uint64_t(angle) * 7);
    EXPECT_GT(r.p_value, kAlpha) << "n=" << exponent << " angle=" << angle << " material " << mat << ": chi2=" << r.chi2
                                 << " dof=" << r.dof << " rejected=" << r.rejected << " expected "
                                 << r.expected_rejected;
    EXPECT_GT(r.dof, 3);
  }
}

INSTANTIATE_TEST_SUITE_P(ExponentsAngles, BrdfChi2,
                         ::testing::Combine(::testing::ValuesIn(kExponents), ::testing::ValuesIn(kAngles)));

// The same machinery must reject a density that is slightly wrong: 10% off in the exponent, or a
// selection probability computed from a different ks.
TEST(BrdfChi2Power, RejectsWrongExponent) {
  Brdfs sampler(mixes(100)), wrong(mixes(110));
  Chi2Result r = run_chi2(sampler, wrong, 0, incident(45), 3);
  EXPECT_LT(r.p_value, 1e-6) << "chi2=" << r.chi2 << " dof=" << r.dof;
}

TEST(BrdfChi2Power, RejectsWrongSelectionProbability) {
  std::vector<Material> m = mixes(10), m2 = m;
  m2[0].ks = Rgb(0.45f);
  Brdfs sampler(m), wrong(m2);
  Chi2Result r = run_chi2(sampler, wrong, 0, incident(45), 4);
  EXPECT_LT(r.p_value, 1e-6) << "chi2=" << r.chi2 << " dof=" << r.dof;
}

TEST(BrdfChi2Power, PValueOfKnownQuantiles) {
  // chi-square quantiles from tables: P(X >= 3.841 | 1 dof) = 0.05, P(X >= 124.342 | 100) = 0.05,
  // P(X >= 23.209 | 10) = 0.01.
  EXPECT_NEAR(metrolux::test::chi2_p_value(3.841459, 1), 0.05, 1e-5);
  EXPECT_NEAR(metrolux::test::chi2_p_value(124.3421, 100), 0.05, 1e-5);
  EXPECT_NEAR(metrolux::test::chi2_p_value(23.20925, 10), 0.01, 1e-6);
  EXPECT_NEAR(metrolux::test::chi2_p_value(2.0, 2), std::exp(-1.0), 1e-12);  // 2 dof: exp(-x/2)
}

}  // namespace
}  // namespace metrolux
