#pragma once
// Statistics for the material tests: chi-square p-values (regularized incomplete gamma), Sidak
// correction, adaptive Simpson quadrature, and a running mean with its standard error.
#include <cmath>
#include <limits>

namespace metrolux::test {

// Regularized upper incomplete gamma Q(a, x) = Γ(a, x)/Γ(a): series for P when x < a + 1,
// Lentz continued fraction for Q otherwise (Numerical Recipes §6.2).
inline double gamma_q(double a, double x) {
  if (x <= 0) return 1.0;
  double log_prefactor = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {
    double term = 1.0 / a, sum = term;
    for (int k = 1; k < 10000; ++k) {
      term *= x / (a + k);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return std::max(0.0, 1.0 - sum * std::exp(log_prefactor));
  }
  constexpr double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-16) break;
  }
  return std::exp(log_prefactor) * h;
}

// P(X >= chi2) for X ~ chi-square with dof degrees of freedom.
inline double chi2_p_value(double chi2, int dof) { return gamma_q(0.5 * dof, 0.5 * chi2); }

// Per-test significance that keeps the family-wise error at alpha over `tests` tests.
inline double sidak(double alpha, int tests) { return 1.0 - std::pow(1.0 - alpha, 1.0 / tests); }

// Adaptive Simpson of f on [a, b] to absolute tolerance tol, or relative tolerance rel of each
// piece (an integrand evaluated in float has a noise floor below which refining never converges),
// Lyness' criterion, depth limited.
template <class F>
double simpson_step(F& f, double a, double b, double fa, double fm, double fb, double whole, double tol, double rel,
                    int depth) {
  double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
  double flm = f(lm), frm = f(rm);
  double left = (m - a) / 6 * (fa + 4 * flm + fm), right = (b - m) / 6 * (fm + 4 * frm + fb);
  double diff = left + right - whole;
  if (depth <= 0 || std::abs(diff) <= 15 * std::max(tol, rel * std::abs(left + right))) return left + right + diff / 15;
  return simpson_step(f, a, m, fa, flm, fm, left, 0.5 * tol, rel, depth - 1) +
         simpson_step(f, m, b, fm, frm, fb, right, 0.5 * tol, rel, depth - 1);
}
// Starts from `pieces` equal pieces so that a narrow peak cannot hide between the first nodes.
template <class F>
double adaptive_simpson(F f, double a, double b, double tol, double rel = 1e-5, int pieces = 4, int depth = 16) {
  double sum = 0, h = (b - a) / pieces;
  for (int i = 0; i < pieces; ++i) {
    double lo = a + i * h, hi = lo + h, mid = lo + 0.5 * h;
    double flo = f(lo), fmid = f(mid), fhi = f(hi);
    sum += simpson_step(f, lo, hi, flo, fmid, fhi, h / 6 * (flo + 4 * fmid + fhi), tol / pieces, rel, depth);
  }
  return sum;
}

// Mean and standard error of a sequence of samples.
struct MeanError {
  double sum = 0, sum2 = 0;
  long n = 0;
  void add(double x) {
    sum += x;
    sum2 += x * x;
    ++n;
  }
  double mean() const { return sum / n; }
  double standard_error() const {
    double m = mean();
    return std::sqrt(std::max(0.0, sum2 / n - m * m) / (n - 1));
  }
};

}  // namespace metrolux::test
