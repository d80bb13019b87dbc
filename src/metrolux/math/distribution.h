#pragma once
// Piecewise-constant discrete distribution over N items with non-negative weights: the one CDF
// used for choosing source patches by power (solver, docs/DESIGN.md §4) and emitters by power
// (direct light). Items keep their index order, so a spatially coherent order of the items
// (Morton) makes nearby u pick nearby items.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace metrolux {

class Distribution1D {
 public:
  Distribution1D() = default;
  // Weights must be finite and >= 0 (negative or NaN weights are treated as 0).
  explicit Distribution1D(const std::vector<double>& weights) { build(weights); }

  void build(const std::vector<double>& weights) {
    cdf_.assign(weights.size() + 1, 0.0);
    for (size_t i = 0; i < weights.size(); ++i) {
      double w = weights[i] > 0 ? weights[i] : 0.0;  // also maps NaN to 0
      cdf_[i + 1] = cdf_[i] + w;
    }
    total_ = cdf_.back();
    if (total_ > 0)
      for (double& c : cdf_) c /= total_;
  }

  size_t size() const { return cdf_.empty() ? 0 : cdf_.size() - 1; }
  double total() const { return total_; }  // sum of the weights
  bool empty() const { return !(total_ > 0); }

  // Cumulative probability of the items before i.
  double cdf(size_t i) const { return cdf_[i]; }
  // Probability of item i (0 for zero-weight items).
  double pmf(size_t i) const { return cdf_[i + 1] - cdf_[i]; }

  // Item for u in [0,1): the i with cdf[i] <= u < cdf[i+1] (never a zero-weight item). If
  // u_rescaled is given, it receives (u - cdf[i]) / pmf(i) in [0,1), to reuse u (paper §2.1).
  // Must not be called when empty().
  size_t sample(double u, double* u_rescaled = nullptr) const {
    auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
    size_t i = static_cast<size_t>(std::max<std::ptrdiff_t>(0, (it - cdf_.begin()) - 1));
    i = std::min(i, size() - 1);
    while (pmf(i) <= 0 && i > 0) --i;            // u exactly at the top of trailing zeros
    while (pmf(i) <= 0 && i + 1 < size()) ++i;   // leading zeros
    if (u_rescaled) *u_rescaled = std::clamp((u - cdf_[i]) / pmf(i), 0.0, std::nextafter(1.0, 0.0));
    return i;
  }

 private:
  std::vector<double> cdf_;
  double total_ = 0;
};

}  // namespace metrolux
