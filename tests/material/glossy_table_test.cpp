// g_n and h_n (docs/DESIGN.md §2.2, §11.1: the tables against direct integration): analytic
// values where they exist, Monte Carlo integration over the hemisphere (an independent method:
// own double-precision sampler and lobe, no 1D reduction), interpolation error, invariants.
#include "metrolux/material/brdf.h"
#include "metrolux/util/error.h"
#include "metrolux/util/rng.h"
#include "stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <tuple>

namespace metrolux {
namespace {

constexpr double kPiD = std::numbers::pi;
const float kExponents[] = {0.0f, 0.5f, 1.0f, 3.0f, 10.0f, 100.0f, 1000.0f, 10000.0f, 100000.0f};

TEST(GlossyTable, NormalIncidenceAlbedoIsOne) {
  for (float n : kExponents) {
    GlossyTable table(n);
    EXPECT_EQ(table.g(1.0f), 1.0f) << "n=" << n;
    EXPECT_NEAR(glossy_albedo_quadrature(n, 1.0).g, 1.0, 1e-12) << "n=" << n;
  }
}

// At cos_i = 1 the lobe is around the normal: with mu_c = (2/(n+2))^(1/n) where the lobe meets
// 1/pi, h = 2 ∫_{mu_c}^1 ((n+2)/(2pi) mu^n - 1/pi) 2 pi mu dmu = 2 (mu_c^2 - mu_c^(n+2)).
TEST(GlossyTable, NormalIncidenceDifferenceAlbedoIsAnalytic) {
  for (float n : kExponents) {
    if (n == 0) continue;
    double mu_c = std::pow(2.0 / (n + 2.0), 1.0 / n);
    double expected = 2 * (mu_c * mu_c - std::pow(mu_c, n + 2.0));
    EXPECT_NEAR(glossy_albedo_quadrature(n, 1.0).h, expected, 1e-5) << "n=" << n;
    EXPECT_NEAR(GlossyTable(n).h(1.0f), expected, 1e-5) << "n=" << n;
  }
  EXPECT_NEAR(GlossyTable(0.0f).h(1.0f), 0.0, 1e-6);  // n = 0 at normal incidence: lobe = 1/pi
}

// At grazing incidence (cos_i = 0) the axis lies in the surface and the visible half of every
// ring around it has mean cosine 2 sqrt(1-mu^2)/(2 pi): g_n(0) = (n+2)/(2 pi) B((n+1)/2, 3/2).
TEST(GlossyTable, GrazingAlbedoIsAnalytic) {
  for (float n : kExponents) {
    double a = (n + 1.0) / 2, b = 1.5;
    double beta = std::exp(std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b));
    double expected = (n + 2.0) / (2 * kPiD) * beta;
    EXPECT_NEAR(glossy_albedo_quadrature(n, 0.0).g, expected, 1e-5) << "n=" << n;
    EXPECT_NEAR(GlossyTable(n).g(0.0f), expected, 1e-5) << "n=" << n;
  }
}

TEST(GlossyTable, BoundsEverywhere) {
  for (float n : kExponents) {
    GlossyTable table(n);
    for (int k = -10; k <= 10010; ++k) {
      float c = k / 10000.0f;
      EXPECT_LE(table.g(c), 1.0f) << "n=" << n << " c=" << c;
      EXPECT_GE(table.g(c), 0.0f) << "n=" << n << " c=" << c;
      EXPECT_GE(table.h(c), 0.0f) << "n=" << n << " c=" << c;
      // |lobe - g/pi| <= lobe + g/pi: h <= 2 g.
      EXPECT_LE(table.h(c), 2 * table.g(c) + 1e-5f) << "n=" << n << " c=" << c;
    }
  }
}

// Linear interpolation between the nodes against the quadrature itself at 4000 points.
TEST(GlossyTable, InterpolationErrorBelow5e4) {
  for (float n : kExponents) {
    GlossyTable table(n);
    double worst = 0;
    for (int k = 0; k <= 4000; ++k) {
      double c = k / 4000.0;
      GlossyAlbedo exact = glossy_albedo_quadrature(n, c);
      worst = std::max({worst, std::abs(table.g(float(c)) - exact.g), std::abs(table.h(float(c)) - exact.h)});
    }
    EXPECT_LT(worst, 5e-4) << "n=" << n;
  }
}

// The build time is measured by bench/brdf_bench.cpp (BM_GlossyTableBuild), not asserted here.

TEST(GlossyTable, RejectsInvalidExponent) {
  EXPECT_THROW(GlossyTable(-1.0f), Error);
  EXPECT_THROW(GlossyTable(std::nanf("")), Error);
}

// ---- Monte Carlo against the tables ------------------------------------------------------------
// Own double-precision sampler of the lobe around r; for h a one-sample mixture with half
// cosine-weighted samples over H+.
struct Dir {
  double x, y, z;
};

class GlossyTableMc : public ::testing::TestWithParam<std::tuple<float, double>> {};

TEST_P(GlossyTableMc, MatchesMonteCarlo) {
  auto [n, c] = GetParam();
  double s = std::sqrt(1 - c * c);
  Dir r{-s, 0, c}, t1{c, 0, s}, t2{0, 1, 0};  // lobe axis and a frame around it
  auto lobe = [&](Dir w) {
    double ca = w.x * r.x + w.y * r.y + w.z * r.z;
    return ca > 0 ? (n + 2.0) / (2 * kPiD) * std::pow(ca, double(n)) : 0.0;
  };
  auto lobe_pdf = [&](Dir w) {
    double ca = w.x * r.x + w.y * r.y + w.z * r.z;
    return ca > 0 ? (n + 1.0) / (2 * kPiD) * std::pow(ca, double(n)) : 0.0;
  };
  GlossyTable table(n);
  double g_table = table.g(float(c));
  metrolux::test::MeanError g_mc, h_mc;
  Rng rng(uint64_t(n * 1000) + uint64_t(c * 1e6), 3);
  constexpr int kN = 400000;
  auto sample_lobe = [&](double u1, double u2) {
    double mu = std::pow(1 - u1, 1 / (n + 1.0)), sa = std::sqrt(std::max(0.0, 1 - mu * mu));
    double phi = 2 * kPiD * u2, a = sa * std::cos(phi), b = sa * std::sin(phi);
    return Dir{mu * r.x + a * t1.x + b * t2.x, mu * r.y + a * t1.y + b * t2.y, mu * r.z + a * t1.z + b * t2.z};
  };
  // g: lobe sampling alone (its support covers the lobe's); estimator lobe cos / pdf.
  for (int i = 0; i < kN; ++i) {
    Dir w = sample_lobe(rng.uniform_double(), rng.uniform_double());
    g_mc.add(w.z > 0 ? lobe(w) * w.z / lobe_pdf(w) : 0.0);
  }
  // h: |lobe - g/pi| is g/pi off the lobe too, so mix in cosine sampling.
  for (int i = 0; i < kN; ++i) {
    double u1 = rng.uniform_double(), u2 = rng.uniform_double();
    Dir w;
    if (rng.uniform() < 0.5f) {
      double rad = std::sqrt(u1), phi = 2 * kPiD * u2;
      w = {rad * std::cos(phi), rad * std::sin(phi), std::sqrt(1 - u1)};
    } else {
      w = sample_lobe(u1, u2);
    }
    if (w.z <= 0) {
      h_mc.add(0);
      continue;
    }
    double q = 0.5 * w.z / kPiD + 0.5 * lobe_pdf(w);
    h_mc.add(std::abs(lobe(w) - g_table / kPiD) * w.z / q);
  }
  // 4.5 standard errors (the cases are few dozen; fixed seeds) plus the tables' own error bound.
  double tol_g = 4.5 * g_mc.standard_error() + 5e-4, tol_h = 4.5 * h_mc.standard_error() + 5e-4;
  EXPECT_NEAR(table.g(float(c)), g_mc.mean(), tol_g) << "n=" << n << " c=" << c << " se " << g_mc.standard_error();
  EXPECT_NEAR(table.h(float(c)), h_mc.mean(), tol_h) << "n=" << n << " c=" << c << " se " << h_mc.standard_error();
  // The test must be sharp enough to see a 1e-2 error.
  EXPECT_LT(g_mc.standard_error(), 1.5e-3);
  EXPECT_LT(h_mc.standard_error(), 1.5e-3);
}

INSTANTIATE_TEST_SUITE_P(ExponentsCosines, GlossyTableMc,
                         ::testing::Combine(::testing::Values(0.0f, 1.0f, 10.0f, 100.0f, 1000.0f, 10000.0f),
                                            ::testing::Values(0.93, 0.6, 0.25, 0.07, 0.015)));

}  // namespace
}  // namespace metrolux
