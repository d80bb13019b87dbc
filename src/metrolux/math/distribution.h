#pragma once
// Piecewise-constant discrete distribution over N items with non-negative weights: the one CDF
// used for choosing source patches by power (solver, docs/DESIGN.md §4) and emitters by power
// (direct light). Items keep their index order, so a spatially coherent order of the items
// (Morton) makes nearby u pick nearby items.
//
// sample() finds u's interval through a guide table (Chen's "index for the inverse CDF"): for a
// power-of-two G of about N/4, guide_[k] is the interval search's answer at u = k/G, so that a
// u in [k/G, (k+1)/G) needs a binary search over guide_[k]..guide_[k+1] only — a few entries,
// usually in one or two cache lines — instead of over the whole CDF (at a million sides, ~20
// dependent cache misses). k/G and u*G are exact in binary floating point (G a power of two),
// so the result is the full binary search's, bit for bit.
//
// The storage is kept across rebuilds: begin_build/end_build refill it without reallocating
// (the solver rebuilds its source distribution every iteration).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace metrolux {

class Distribution1D {
 public:
  Distribution1D() = default;
  // Weights must be finite and >= 0 (negative or NaN weights are treated as 0).
  explicit Distribution1D(const std::vector<double>& weights) { build(weights); }

  void build(const std::vector<double>& weights) {
    cdf_.resize(weights.size() + 1);
    cdf_[0] = 0.0;
    double sum = 0.0;
    for (size_t i = 0; i < weights.size(); ++i) cdf_[i + 1] = sum += weights[i] > 0 ? weights[i] : 0.0;  // NaN -> 0
    finish(sum);
  }

  // In-place build: the caller writes the n weights into the returned span (from any threads),
  // then calls end_build(). The span is invalidated by the next begin_build.
  std::span<double> begin_build(size_t n) {
    cdf_.resize(n + 1);
    return {cdf_.data() + 1, n};
  }
  void end_build() {
    end_build([](size_t, double w) { return w; });
  }
  // The same with item i's weight weight_of(i, w), w what the caller wrote for it: a last
  // per-item pass fused with the prefix sum.
  template <class WeightOf>
  void end_build(WeightOf weight_of) {
    cdf_[0] = 0.0;
    double sum = 0.0;
    for (size_t i = 1; i < cdf_.size(); ++i) {
      const double w = weight_of(i - 1, cdf_[i]);
      cdf_[i] = sum += w > 0 ? w : 0.0;  // also maps NaN to 0
    }
    finish(sum);
  }

  size_t size() const { return cdf_.empty() ? 0 : cdf_.size() - 1; }
  double total() const { return total_; }  // sum of the weights
  bool empty() const { return !(total_ > 0); }

  // Cumulative probability of the items before i.
  double cdf(size_t i) const { return cdf_[i]; }
  // Probability of item i (0 for zero-weight items).
  double pmf(size_t i) const { return cdf_[i + 1] - cdf_[i]; }
  // Starts loading what pmf(i) and cdf(i) read (a prefetch; no effect on any result).
  void prefetch(size_t i) const { __builtin_prefetch(&cdf_[i]); }

  // Item for u in [0,1): the i with cdf[i] <= u < cdf[i+1] (never a zero-weight item). If
  // u_rescaled is given, it receives (u - cdf[i]) / pmf(i) in [0,1), to reuse u (paper §2.1).
  // Must not be called when empty().
  size_t sample(double u, double* u_rescaled = nullptr) const {
    const double scaled = u * static_cast<double>(guide_size_);  // exact: a power of two
    const size_t k = scaled > 0 ? std::min(static_cast<size_t>(scaled), guide_size_ - 1) : 0;
    // The answer of the full search lies in [guide_[k], guide_[k+1]] (monotone in u).
    auto it = std::upper_bound(cdf_.begin() + guide_[k], cdf_.begin() + guide_[k + 1], u);
    size_t i = static_cast<size_t>(std::max<std::ptrdiff_t>(0, (it - cdf_.begin()) - 1));
    i = std::min(i, size() - 1);
    while (pmf(i) <= 0 && i > 0) --i;           // u exactly at the top of trailing zeros
    while (pmf(i) <= 0 && i + 1 < size()) ++i;  // leading zeros
    if (u_rescaled) *u_rescaled = std::clamp((u - cdf_[i]) / pmf(i), 0.0, std::nextafter(1.0, 0.0));
    return i;
  }

  // Bytes held per item (CDF and guide table), for memory figures.
  double bytes_per_item() const {
    return size() > 0 ? static_cast<double>(cdf_.capacity() * sizeof(double) + guide_.capacity() * sizeof(uint32_t)) /
                            static_cast<double>(size())
                      : 0.0;
  }

 private:
  // Normalises the running sums by their total and builds the guide table in the same pass:
  // guide_[k] = index of the first cdf_ entry > k/G (upper_bound), k = 0..G.
  void finish(double sum) {
    total_ = sum;
    size_t g = 1;
    while (g * 4 < size()) g *= 2;
    guide_size_ = g;
    guide_.resize(g + 1);
    const bool normalise = total_ > 0;
    const double inv_g = 1.0 / static_cast<double>(g);  // exact: a power of two
    size_t k = 0;
    for (size_t j = 0; j < cdf_.size(); ++j) {
      if (normalise) cdf_[j] /= total_;
      while (k <= g && cdf_[j] > static_cast<double>(k) * inv_g) guide_[k++] = static_cast<uint32_t>(j);
    }
    for (; k <= g; ++k) guide_[k] = static_cast<uint32_t>(cdf_.size());
  }

  std::vector<double> cdf_;
  std::vector<uint32_t> guide_ = {0, 0};
  size_t guide_size_ = 1;
  double total_ = 0;
};

}  // namespace metrolux
