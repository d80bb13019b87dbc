// The Metropolis chain on its own (docs/DESIGN.md §6.1-6.2): its step loop
// (MetropolisChain::run_steps, which the solver runs with the basic method as its target) on small
// analytic targets over U instead of rays: the small step's wrap and symmetry, the large steps' uniformity, detailed
// balance (the flow between two regions equals the flow back) and the chain's histogram against
// the target by chi-square in 1D and 4D. A chain that accepts everything must fail the same
// chi-square test, so the test can see a wrong chain.
#include "metrolux/solver/metropolis_chain.h"
#include "metrolux/solver/stratified_sequence.h"

#include "material/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <array>
#include <functional>
#include <span>
#include <map>
#include <vector>

namespace metrolux {
namespace {

using test::chi2_p_value;

struct Empty {};

// Circular displacement of b from a on [0, 1): in [-1/2, 1/2).
double circular_offset(double a, double b) {
  double d = b - a;
  return d - std::floor(d + 0.5);
}

// A target of MetropolisChain::run_steps (the step loop the solver runs) over an analytic
// importance: independent proposals from `draw` (uniform in U by default) with density `density`
// (1 by default), small steps from `small` (the paper's box by default), every step shown to
// `seen` after the decision.
struct AnalyticTarget {
  using Candidate = ChainCandidate<Empty>;
  std::function<double(const UnitPoint&)> importance;
  std::function<UnitPoint(Rng&)> draw = [](Rng& rng) { return uniform_point(rng); };
  std::function<double(const UnitPoint&)> density = [](const UnitPoint&) { return 1.0; };
  std::function<UnitPoint(const MetropolisChain<Empty>&, Rng&)> small = [](const MetropolisChain<Empty>& c, Rng& rng) {
    return perturb(c.point(), c.parameters().small_step_size, rng);
  };
  std::function<void(const ChainStep&, const Candidate&)> seen;

  static constexpr size_t kBlock = 8;
  std::array<Candidate, kBlock> drawn{};
  Candidate small_candidate;

  bool stop(long long) const { return false; }
  void draw_independent(size_t i, Rng& rng) { drawn[i].u = draw(rng); }
  void map_independent(std::span<const bool> independent) {
    for (size_t i = 0; i < independent.size(); ++i)
      if (independent[i]) evaluate(drawn[i]);
  }
  Candidate& independent(size_t i) { return drawn[i]; }
  Candidate& small_step(const MetropolisChain<Empty>& chain, Rng& rng) {
    small_candidate.u = small(chain, rng);
    evaluate(small_candidate);
    return small_candidate;
  }
  void record(const ChainStep& step, const Candidate& p) {
    if (seen) seen(step, p);
  }
  void evaluate(Candidate& c) const {
    c.importance = importance(c.u);
    c.density = density(c.u);
  }
};

void run(MetropolisChain<Empty>& chain, long long steps, AnalyticTarget& target) {
  chain.run_steps<AnalyticTarget::kBlock>(steps, target);
}

TEST(MetropolisChain, PerturbationStaysInTheCubeAndWrapsAroundIt) {
  Rng rng(11, 0);
  const double size = 0.1;
  const UnitPoint u{0.98, 0.01, 0.5, 0.0};
  int wrapped_high = 0, wrapped_low = 0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) {
    const UnitPoint v = perturb(u, size, rng);
    for (int i = 0; i < 4; ++i) {
      ASSERT_GE(v[i], 0.0);
      ASSERT_LT(v[i], 1.0);
      ASSERT_LE(std::abs(circular_offset(u[i], v[i])), 0.5 * size + 1e-12) << "coordinate " << i;
    }
    wrapped_high += v[0] < 0.5;  // 0.98 + d beyond 1 came back near 0
    wrapped_low += v[1] > 0.5;   // 0.01 + d below 0 came back near 1
  }
  // The box around 0.98 reaches 1.03 (30% of it beyond 1), the one around 0.01 reaches -0.04 (40%).
  auto z = [n](int count, double p) { return (count - n * p) / std::sqrt(n * p * (1 - p)); };
  EXPECT_LT(std::abs(z(wrapped_high, 0.3)), 5.0) << wrapped_high;
  EXPECT_LT(std::abs(z(wrapped_low, 0.4)), 5.0) << wrapped_low;
}

// The displacement is uniform on [-s/2, s/2) wherever u is, edges included (chi-square), and
// T(a -> cell at b) = T(b -> cell at a) for a pair of points on either side of the wrap.
TEST(MetropolisChain, PerturbationIsUniformAndSymmetric) {
  Rng rng(12, 0);
  const double size = 0.2;
  constexpr int kBins = 20;
  for (double start : {0.0, 0.03, 0.5, 0.97, std::nextafter(1.0, 0.0)}) {
    std::vector<double> counts(kBins, 0.0);
    const int n = 40000;
    for (int k = 0; k < n; ++k) {
      const UnitPoint v = perturb(UnitPoint{start, start, start, start}, size, rng);
      for (int i = 0; i < 4; ++i) {
        const double d = circular_offset(start, v[i]) / size + 0.5;  // in [0, 1]
        counts[std::min(kBins - 1, static_cast<int>(d * kBins))] += 1;
      }
    }
    double chi2 = 0;
    const double expected = 4.0 * n / kBins;
    for (double c : counts) chi2 += (c - expected) * (c - expected) / expected;
    EXPECT_GT(chi2_p_value(chi2, kBins - 1), 1e-4) << "u = " << start << ", chi2 = " << chi2;
  }
  // Symmetry across the wrap: a = 0.96 and b = 0.03 are 0.07 apart on the circle.
  const double a = 0.96, b = 0.03, half_cell = 0.005;
  const int n = 200000;
  int a_to_b = 0, b_to_a = 0;
  for (int k = 0; k < n; ++k) {
    a_to_b += std::abs(circular_offset(b, perturb(UnitPoint{a, a, a, a}, size, rng)[0])) < half_cell;
    b_to_a += std::abs(circular_offset(a, perturb(UnitPoint{b, b, b, b}, size, rng)[0])) < half_cell;
  }
  const double expected = n * (2 * half_cell / size);
  EXPECT_LT(std::abs(a_to_b - b_to_a), 5.0 * std::sqrt(static_cast<double>(a_to_b + b_to_a)));
  EXPECT_LT(std::abs(a_to_b - expected), 5.0 * std::sqrt(expected));
}

TEST(MetropolisChain, LargeStepsAreUniformAndComeWithTheirProbability) {
  MetropolisChain<Empty> chain(Rng(13, 0), ChainParameters{0.3, 0.1});
  chain.set_state(UnitPoint{0.5, 0.5, 0.5, 0.5}, Empty{}, 1.0);
  constexpr int kBins = 10;
  std::vector<double> counts(kBins, 0.0);
  const int n = 100000;
  int large = 0, seen = 0;
  AnalyticTarget target;
  target.importance = [](const UnitPoint&) { return 0.0; };  // nothing is accepted: the state stays
  target.seen = [&](const ChainStep& step, const AnalyticTarget::Candidate& p) {
    ++seen;
    EXPECT_FALSE(step.moved);
    if (!step.independent) {
      for (int i = 0; i < 4; ++i) EXPECT_LE(std::abs(p.u[i] - 0.5), 0.05 + 1e-12);
      return;
    }
    ++large;
    for (int i = 0; i < 4; ++i) counts[static_cast<int>(p.u[i] * kBins)] += 1;
  };
  run(chain, n, target);
  EXPECT_EQ(seen, n);
  EXPECT_LT(std::abs(large - 0.3 * n), 5.0 * std::sqrt(n * 0.3 * 0.7));
  double chi2 = 0;
  const double expected = 4.0 * large / kBins;
  for (double c : counts) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_GT(chi2_p_value(chi2, kBins - 1), 1e-4) << chi2;
}

TEST(MetropolisChain, AcceptanceIsTheImportanceRatioAndRejectionKeepsTheState) {
  EXPECT_DOUBLE_EQ(acceptance_probability(2.0, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(acceptance_probability(2.0, 3.0), 1.0);
  EXPECT_DOUBLE_EQ(acceptance_probability(2.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(independent_acceptance(2.0, 1.0, 1.0, 2.0), 0.25);
  MetropolisChain<Empty> chain(Rng(14, 0), ChainParameters{});
  EXPECT_FALSE(chain.has_state());
  const UnitPoint start{0.1, 0.2, 0.3, 0.4};
  chain.set_state(start, Empty{}, 2.0, 1.0);
  ASSERT_TRUE(chain.has_state());
  EXPECT_DOUBLE_EQ(chain.acceptance(AnalyticTarget::Candidate{start, {}, 1.0, 1.0}, false), 0.5);
  EXPECT_DOUBLE_EQ(chain.acceptance(AnalyticTarget::Candidate{start, {}, 1.0, 2.0}, true), 0.25);
  int accepted = 0;
  const int n = 20000;
  AnalyticTarget target;
  target.importance = [](const UnitPoint&) { return 1.0; };
  UnitPoint proposed{};
  target.seen = [&](const ChainStep& step, const AnalyticTarget::Candidate& p) {
    EXPECT_DOUBLE_EQ(step.acceptance, 0.5);
    EXPECT_DOUBLE_EQ(step.importance, 2.0);
    proposed = p.u;
  };
  for (int k = 0; k < n; ++k) {
    run(chain, 1, target);
    if (chain.importance() == 1.0) {
      ++accepted;
      EXPECT_EQ(chain.point(), proposed);
      chain.set_state(start, Empty{}, 2.0);
    } else {
      EXPECT_EQ(chain.point(), start);
    }
  }
  EXPECT_LT(std::abs(accepted - 0.5 * n), 5.0 * std::sqrt(0.25 * n));
  // An impossible proposal is never taken.
  AnalyticTarget impossible;
  impossible.importance = [](const UnitPoint&) { return 0.0; };
  run(chain, 1000, impossible);
  EXPECT_EQ(chain.point(), start);
}

// ---- the chain against a target ------------------------------------------------------------

// A 1D target on u[0] with a hole (I = 0: the target "rejects" those points), a peak near 0 so
// that the wrap matters, and a slope.
double target_1d(double x) {
  if (x >= 0.45 && x < 0.55) return 0.0;
  return 0.3 + 2.0 * x + 5.0 * std::exp(-std::pow((x - 0.03) / 0.06, 2.0));
}

// Separable 4D target: the product of one factor per coordinate.
double factor(int i, double x) {
  switch (i) {
    case 0:
      return target_1d(x);
    case 1:
      return 1.5 - x;
    case 2:
      return 0.2 + std::pow(std::sin(3.14159265358979 * x), 2.0);
    default:
      return x > 0.8 ? 3.0 : 1.0;
  }
}
double target_4d(const UnitPoint& u) { return factor(0, u[0]) * factor(1, u[1]) * factor(2, u[2]) * factor(3, u[3]); }

// Integral of factor i over [a, b) (composite Simpson; every factor is smooth inside the bins
// used below, whose edges include 0.45, 0.55 and 0.8).
double factor_integral(int i, double a, double b) {
  const int n = 2000;
  const double h = (b - a) / n;
  double s = factor(i, a + 1e-12) + factor(i, b - 1e-12);
  for (int k = 1; k < n; ++k) s += (k % 2 ? 4.0 : 2.0) * factor(i, a + k * h);
  return s * h / 3.0;
}

struct Histogram {
  std::vector<double> observed, expected;
  double p_value() const {
    double chi2 = 0;
    int dof = -1;
    for (size_t k = 0; k < observed.size(); ++k) {
      if (expected[k] <= 0) continue;
      chi2 += (observed[k] - expected[k]) * (observed[k] - expected[k]) / expected[k];
      ++dof;
    }
    return chi2_p_value(chi2, dof);
  }
};

// `chains` independent chains, each started at a uniform point with I > 0 and run `steps`
// steps; the final states are binned by bin_of. accept_all: a wrong chain that ignores I.
template <class Target, class BinOf>
std::vector<double> final_states(Target target, BinOf bin_of, size_t bins, const ChainParameters& params, int chains,
                                 int steps, bool accept_all = false) {
  std::vector<double> counts(bins, 0.0);
  AnalyticTarget analytic;
  // The wrong chain sees the indicator of the target's support: it accepts every valid proposal.
  analytic.importance = [&](const UnitPoint& u) { return accept_all ? (target(u) > 0 ? 1.0 : 0.0) : target(u); };
  for (int c = 0; c < chains; ++c) {
    MetropolisChain<Empty> chain(Rng(21, static_cast<uint64_t>(c)), params);
    for (;;) {
      const UnitPoint u = uniform_point(chain.rng());
      if (target(u) > 0) {
        chain.set_state(u, Empty{}, analytic.importance(u));
        break;
      }
    }
    run(chain, steps, analytic);
    counts[bin_of(chain.point())] += 1;
  }
  return counts;
}

TEST(MetropolisChain, HistogramMatchesA1DTargetByChiSquare) {
  constexpr int kBins = 20;  // width 0.05: the hole [0.45, 0.55) is exactly bins 9 and 10
  const int chains = 20000;
  const ChainParameters params{0.25, 0.2};
  auto target = [](const UnitPoint& u) { return target_1d(u[0]); };
  auto bin_of = [](const UnitPoint& u) { return std::min(kBins - 1, static_cast<int>(u[0] * kBins)); };
  Histogram h;
  double total = factor_integral(0, 0.0, 0.45) + factor_integral(0, 0.55, 1.0);
  for (int k = 0; k < kBins; ++k) {
    const double a = k / double(kBins), b = (k + 1) / double(kBins);
    h.expected.push_back(k == 9 || k == 10 ? 0.0 : chains * factor_integral(0, a, b) / total);
  }
  h.observed = final_states(target, bin_of, kBins, params, chains, 200);
  EXPECT_EQ(h.observed[9] + h.observed[10], 0.0) << "the chain entered the zero-importance hole";
  EXPECT_GT(h.p_value(), 1e-3);

  // The test can fail: a chain that accepts every valid proposal samples the uniform density.
  Histogram wrong = h;
  wrong.observed = final_states(target, bin_of, kBins, params, chains, 200, /*accept_all=*/true);
  EXPECT_LT(wrong.p_value(), 1e-9);
}

TEST(MetropolisChain, HistogramMatchesA4DTargetByChiSquare) {
  // 3 bins per coordinate (81 cells), edges chosen where the factors have their kinks.
  const std::vector<std::vector<double>> edges{
      {0.0, 0.2, 0.45, 1.0}, {0.0, 0.3, 0.6, 1.0}, {0.0, 0.33, 0.66, 1.0}, {0.0, 0.5, 0.8, 1.0}};
  auto bin1 = [&](int i, double x) {
    int b = 0;
    while (b < 2 && x >= edges[i][b + 1]) ++b;
    return b;
  };
  auto bin_of = [&](const UnitPoint& u) {
    return ((bin1(0, u[0]) * 3 + bin1(1, u[1])) * 3 + bin1(2, u[2])) * 3 + bin1(3, u[3]);
  };
  std::vector<std::vector<double>> p(4);
  for (int i = 0; i < 4; ++i) {
    double total = 0;
    for (int b = 0; b < 3; ++b) {
      double lo = edges[i][b], hi = edges[i][b + 1];
      const double v = i == 0 && b == 2 ? factor_integral(0, 0.55, 1.0) : factor_integral(i, lo, hi);
      p[i].push_back(v);
      total += v;
    }
    for (double& v : p[i]) v /= total;
  }
  const int chains = 30000;
  Histogram h;
  h.expected.resize(81);
  for (int c = 0; c < 81; ++c)
    h.expected[c] = chains * p[0][c / 27] * p[1][(c / 9) % 3] * p[2][(c / 3) % 3] * p[3][c % 3];
  h.observed = final_states(target_4d, bin_of, 81, ChainParameters{0.3, 0.15}, chains, 200);
  EXPECT_GT(h.p_value(), 1e-3);
}

// Detailed balance itself: started at the target density (exact, by rejection sampling), one
// step moves as much probability from region A to region B as from B to A, for every pair of
// regions (the counts n_AB and n_BA agree; chi-square over the pairs).
TEST(MetropolisChain, DetailedBalanceOnA1DTarget) {
  constexpr int kRegions = 10;
  const ChainParameters params{0.3, 0.25};
  const double max_target = 5.5;  // above target_1d everywhere (its peak is ~5.4)
  std::map<std::pair<int, int>, double> flow;
  Rng start_rng(31, 0);
  const int chains = 200000;
  AnalyticTarget target;
  target.importance = [](const UnitPoint& u) { return target_1d(u[0]); };
  for (int c = 0; c < chains; ++c) {
    UnitPoint u;
    do u = uniform_point(start_rng);
    while (!(start_rng.uniform_double() * max_target < target_1d(u[0])));
    MetropolisChain<Empty> chain(Rng(32, static_cast<uint64_t>(c)), params);
    chain.set_state(u, Empty{}, target_1d(u[0]));
    const int from = static_cast<int>(chain.point()[0] * kRegions);
    run(chain, 1, target);
    const int to = static_cast<int>(chain.point()[0] * kRegions);
    if (from != to) flow[{from, to}] += 1;
  }
  double chi2 = 0;
  int dof = 0;
  for (int a = 0; a < kRegions; ++a)
    for (int b = a + 1; b < kRegions; ++b) {
      const double ab = flow[{a, b}], ba = flow[{b, a}];
      if (ab + ba < 20) continue;
      chi2 += (ab - ba) * (ab - ba) / (ab + ba);
      ++dof;
    }
  ASSERT_GT(dof, 20);
  EXPECT_GT(chi2_p_value(chi2, dof), 1e-3) << "chi2 " << chi2 << " over " << dof << " pairs";
}

// The solver's proposals (docs/DESIGN.md §6.1, §6.5) on the same analytic 1D target: small steps
// that stay inside the interval of a fixed partition of [0, 1) (the source's CDF interval in the
// solver), and independent steps from a non-uniform density Q accepted with
// (I(v)/Q(v)) / (I(u)/Q(u)). The chain's histogram must match the target by chi-square; the same
// chain accepting with the plain ratio I(v)/I(u) (ignoring Q) must fail.
namespace {

// A partition of [0, 1) with unequal intervals (edges at cumulative "powers").
const std::vector<double> kPartition{0.0, 0.07, 0.1, 0.35, 0.36, 0.6, 0.9, 1.0};

// Q: half uniform, half a triangle density on [0.3, 1.3) wrapped around [0, 1), peaked at 0.8
// (pdf (0.5 - d) / 0.25 at distance d < 0.5 from 0.8: the sum of two uniforms on [0, 0.5)).
double q_peak_pdf(double x) {
  double d = std::abs(x - 0.8);
  d = std::min(d, 1.0 - d);  // wrapped around [0, 1)
  return d < 0.5 ? (0.5 - d) / 0.25 : 0.0;
}
double q_density(double x) { return 0.5 + 0.5 * q_peak_pdf(x); }
double q_draw(Rng& rng) {
  if (rng.uniform_double() < 0.5) return rng.uniform_double();
  // Triangle on [0.3, 1.3): the sum of two uniforms on [0, 0.5), shifted.
  double x = 0.3 + 0.5 * rng.uniform_double() + 0.5 * rng.uniform_double();
  x -= std::floor(x);
  return x < 1.0 ? x : 0.0;
}

// Where the independent steps' numbers come from: the chain's Rng, the chain's stratified
// sequence (solver/stratified_sequence.h, docs/DESIGN.md §6.6: the choice between the uniform
// and the peaked part from its choice stream, the uniform point from its 4D stream, the triangle
// from a 2D one), or, deliberately broken, the scrambled Sobol points in their own order, without
// the sequence's shuffle (each point the last one mirrored into the other half of every
// coordinate).
enum class Numbers { pseudo_random, stratified, sobol_order };

struct IndependentNumbers {
  Numbers kind;
  StratifiedSequence seq;
  uint32_t seed;
  uint32_t index[StratifiedSequence::kStreams] = {};
  template <int D>
  std::array<double, D> next(StratifiedSequence::Stream stream) {
    if (kind == Numbers::stratified) return seq.next<D>(stream);
    std::array<double, D> v{};
    for (int j = 0; j < D; ++j)
      v[j] = owen_sobol_double(index[stream], j, static_cast<uint32_t>(seed + 7 * stream + j));
    ++index[stream];
    return v;
  }
  // A point of Q (q_density): the peaked part's u[0] from the triangle.
  UnitPoint draw() {
    using S = StratifiedSequence;
    UnitPoint u = next<4>(S::kUniform);
    if (next<1>(S::kChoice)[0] < 0.5) return u;
    // Triangle on [0.3, 1.3): the sum of two uniforms on [0, 0.5), shifted.
    const std::array<double, 2> t = next<2>(S::kConnection);
    double x = 0.3 + 0.5 * t[0] + 0.5 * t[1];
    x -= std::floor(x);
    u[0] = x < 1.0 ? x : 0.0;
    return u;
  }
};

std::vector<double> final_states_mixed(int bins, int chains, int steps, bool ignore_q,
                                       Numbers numbers = Numbers::pseudo_random) {
  std::vector<double> counts(static_cast<size_t>(bins), 0.0);
  const ChainParameters params{0.4, 0.3};
  for (int c = 0; c < chains; ++c) {
    MetropolisChain<Empty> chain(Rng(31, static_cast<uint64_t>(c)), params);
    const uint64_t seed = splitmix64(static_cast<uint64_t>(c));
    IndependentNumbers sequence{numbers, StratifiedSequence(seed), static_cast<uint32_t>(seed >> 32)};
    AnalyticTarget target;
    target.importance = [](const UnitPoint& u) { return target_1d(u[0]); };
    // The wrong chain is told Q = 1: it accepts its independent steps with the plain ratio.
    target.density = [ignore_q](const UnitPoint& u) { return ignore_q ? 1.0 : q_density(u[0]); };
    target.draw = [&](Rng& rng) {
      if (numbers != Numbers::pseudo_random) return sequence.draw();
      UnitPoint u = uniform_point(rng);
      u[0] = q_draw(rng);
      return u;
    };
    target.small = [](const MetropolisChain<Empty>& ch, Rng& rng) {
      const double x = ch.point()[0];
      size_t j = 0;
      while (x >= kPartition[j + 1]) ++j;
      return perturb_in_interval(ch.point(), kPartition[j], kPartition[j + 1] - kPartition[j],
                                 ch.parameters().small_step_size, rng);
    };
    for (;;) {
      const UnitPoint u = uniform_point(chain.rng());
      if (target_1d(u[0]) > 0) {
        chain.set_state(u, Empty{}, target_1d(u[0]), target.density(u));
        break;
      }
    }
    run(chain, steps, target);
    counts[static_cast<size_t>(std::min(bins - 1, static_cast<int>(chain.point()[0] * bins)))] += 1;
  }
  return counts;
}

}  // namespace

TEST(MetropolisChain, LocalStepsStayInTheirIntervalAndAreUniformThere) {
  Rng rng(13, 0);
  const double lo = 0.35, width = 0.01, size = 0.2;
  constexpr int kBins = 20;
  for (double start : {lo, lo + 0.001, lo + 0.5 * width, std::nextafter(lo + width, 0.0)}) {
    std::vector<double> counts(kBins, 0.0);
    const int n = 40000;
    const UnitPoint u{start, 0.5, 0.5, 0.5};
    for (int k = 0; k < n; ++k) {
      const UnitPoint v = perturb_in_interval(u, lo, width, size, rng);
      ASSERT_GE(v[0], lo);
      ASSERT_LT(v[0], lo + width);
      // The rescaled displacement is uniform on [-size/2, size/2) around the rescaled start.
      const double d = circular_offset((start - lo) / width, (v[0] - lo) / width);
      ASSERT_LE(std::abs(d), 0.5 * size + 1e-9);
      counts[std::min(kBins - 1, static_cast<int>((d / size + 0.5) * kBins))] += 1;
    }
    double chi2 = 0;
    for (double c : counts) chi2 += (c - n / double(kBins)) * (c - n / double(kBins)) / (n / double(kBins));
    EXPECT_GT(chi2_p_value(chi2, kBins - 1), 1e-4) << "start " << start << ", chi2 = " << chi2;
  }
}

// The expected final states of `chains` chains on target_1d in `bins` (20: the hole is bins 9, 10).
std::vector<double> expected_1d(int bins, int chains) {
  std::vector<double> expected;
  const double total = factor_integral(0, 0.0, 0.45) + factor_integral(0, 0.55, 1.0);
  for (int k = 0; k < bins; ++k) {
    const double a = k / double(bins), b = (k + 1) / double(bins);
    expected.push_back(k == 9 || k == 10 ? 0.0 : chains * factor_integral(0, a, b) / total);
  }
  return expected;
}

TEST(MetropolisChain, IndependenceAndLocalStepsKeepA1DTargetByChiSquare) {
  constexpr int kBins = 20;
  const int chains = 20000;
  Histogram h;
  h.expected = expected_1d(kBins, chains);
  h.observed = final_states_mixed(kBins, chains, 200, /*ignore_q=*/false);
  EXPECT_EQ(h.observed[9] + h.observed[10], 0.0) << "the chain entered the zero-importance hole";
  EXPECT_GT(h.p_value(), 1e-3);
  // The test can fail: ignoring Q in the acceptance over-weights where Q is high.
  Histogram wrong = h;
  wrong.observed = final_states_mixed(kBins, chains, 200, /*ignore_q=*/true);
  EXPECT_LT(wrong.p_value(), 1e-9);
}

// The same chain with its independent proposals from a stratified sequence (docs/DESIGN.md §6.6):
// each proposal is still distributed as Q, and in the sequence's shuffled order consecutive ones
// are no more related than two random points of a block, so the chain keeps the target. In Sobol
// order it does not: with 80,000 chains bins 5-8 held 7-9% too few final states (p < 1e-9).
TEST(MetropolisChain, StratifiedIndependentProposalsKeepA1DTargetByChiSquare) {
  constexpr int kBins = 20;
  const int chains = 80000;
  Histogram h;
  h.expected = expected_1d(kBins, chains);
  h.observed = final_states_mixed(kBins, chains, 200, /*ignore_q=*/false, Numbers::stratified);
  EXPECT_EQ(h.observed[9] + h.observed[10], 0.0) << "the chain entered the zero-importance hole";
  EXPECT_GT(h.p_value(), 1e-3);
  Histogram wrong = h;
  wrong.observed = final_states_mixed(kBins, chains, 200, /*ignore_q=*/false, Numbers::sobol_order);
  EXPECT_LT(wrong.p_value(), 1e-6);
}

}  // namespace
}  // namespace metrolux
