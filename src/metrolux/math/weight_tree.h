#pragma once
// A discrete distribution over N items whose weights are linear in three per-item columns with
// global coefficients, kept so that changing one item costs O(1) and all weights can change at
// once (docs/DESIGN.md §7.3, "The distributions"):
//
//     w_i = m_i * max(0, k0 c_i0 + k1 c_i1 + k2 c_i2)
//
// The columns c_i (three floats per item) are what changes per item (update); the coefficients k
// (set_coefficients) change all weights at once; the multiplier m_i >= 0 is a fixed function of
// the item (the Multiplier functor, evaluated where needed: its value is part of the sums, so a
// new one needs rebuild()). The solver keeps its source sides by power this way (columns:
// emission, per-unit-b and absolute sums; coefficients 1, b̄/n, 1/n: the global factors applied
// at read time, so an iteration changes only the sides it touched) and its receivers the same way
// with the complement as the multiplier.
//
// Layout: a tree of three levels. The items in groups of kGroup, whose column sums (times m, in
// double) are kept per group; the groups in blocks of kGroup (kBlockItems = 64 items), whose
// column sums are kept per block; and over the blocks a Distribution1D of the block weights
// k · S_block (its prefix sum and guide table), rebuilt by refresh() from the block sums: one
// pass over N / 64 blocks, no per-item work. An update recomputes its group's and its block's
// sums from their members (never adjusted by differences, so an emptied group is exactly zero and
// nothing drifts). sample() finds the block through the guide table, then the group and the item
// by scanning kGroup sums each (adjacent cache lines): three dependent steps, as cheap as the
// flat CDF it replaces, where a binary tree's walk took log2 N dependent loads and made each
// sample about four times as expensive (measured, docs/RESULTS.md). cdf(i) adds the same terms in
// the same order as sample(), so sample's interval of item i is [cdf(i), cdf(i) + pmf(i)) up to
// the rounding of the block's offset. Items keep their index order (the solver's sides are in
// Morton order: nearby u pick nearby sides).
//
// Cost: update O(kGroup); refresh (after updates or new coefficients, before sampling) O(N / 64);
// sample O(1) expected (the guide table's) plus 2 kGroup weights.
#include "metrolux/math/distribution.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace metrolux {

struct UnitMultiplier {
  double operator()(size_t) const { return 1.0; }
};

template <class Multiplier = UnitMultiplier>
class WeightTree {
 public:
  static constexpr size_t kGroup = 8;                     // items per group, groups per block
  static constexpr size_t kBlockItems = kGroup * kGroup;  // items per block
  using Columns = std::array<float, 3>;
  // A column as stored: the top 16 bits of the float (bfloat16: 8 exponent bits, 8 significant
  // bits, rounded to nearest), 6 bytes a leaf instead of 12. The sums, the weights, pmf and the
  // sampling all use the stored values, so the distribution is exactly the one pmf() reports
  // (what an estimator divides by); only how close the weights follow the columns given changes
  // (within 0.4%, docs/DESIGN.md §7.3).
  static uint16_t encode(float x) {
    uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    b += 0x7fffu + ((b >> 16) & 1u);
    return static_cast<uint16_t>(b >> 16);
  }
  static float decode(uint16_t h) {
    const uint32_t b = static_cast<uint32_t>(h) << 16;
    float x;
    std::memcpy(&x, &b, sizeof x);
    return x;
  }

  WeightTree() = default;
  // n items with all columns 0 and the multiplier m; coefficients (1, 1, 1); refreshed (empty).
  void reset(size_t n, Multiplier m = Multiplier{}) {
    m_ = m;
    n_ = n;
    leaves_.assign(n, Leaf{0, 0, 0});
    groups_.assign((n + kGroup - 1) / kGroup, Sums{});
    blocks_.assign((n + kBlockItems - 1) / kBlockItems, Sums{});
    refresh();
  }

  size_t size() const { return n_; }

  // Sets item i's columns (as stored: rounded, encode) without touching the sums (then
  // rebuild()): a full refill.
  void set_columns(size_t i, const Columns& c) { leaves_[i] = {encode(c[0]), encode(c[1]), encode(c[2])}; }
  // Sets item i's columns and recomputes its group's and block's sums (O(kGroup)); call refresh()
  // (or set_coefficients) before the next sample.
  void update(size_t i, const Columns& c) {
    set_columns(i, c);
    groups_[i / kGroup] = group_sums(i / kGroup);
    blocks_[i / kBlockItems] = block_sums(i / kBlockItems);
  }
  // Item i's columns as stored.
  Columns columns(size_t i) const {
    const Leaf& l = leaves_[i];
    return {decode(l[0]), decode(l[1]), decode(l[2])};
  }

  // A new multiplier (m_i of every item), then every sum recomputed from the columns (O(N)).
  void set_multiplier(Multiplier m) {
    m_ = m;
    rebuild();
  }
  const Multiplier& multiplier() const { return m_; }
  // Every group's and block's sums from the columns (O(N)), then refresh().
  void rebuild() {
    for (size_t g = 0; g < groups_.size(); ++g) groups_[g] = group_sums(g);
    for (size_t b = 0; b < blocks_.size(); ++b) blocks_[b] = block_sums(b);
    refresh();
  }
  // New coefficients, then refresh().
  void set_coefficients(double k0, double k1, double k2) {
    k_ = {k0, k1, k2};
    refresh();
  }
  // The blocks' distribution from their sums and the coefficients: O(N / kBlockItems).
  void refresh() {
    const std::span<double> w = top_.begin_build(blocks_.size());
    for (size_t b = 0; b < blocks_.size(); ++b) w[b] = weight_of(blocks_[b]);
    top_.end_build();
    total_ = top_.total();
  }

  double total() const { return total_; }  // sum of the weights (as of the last refresh)
  bool empty() const { return !(total_ > 0); }

  // Item i's weight w_i.
  double weight(size_t i) const {
    const Columns c = columns(i);
    const double w = k_[0] * c[0] + k_[1] * c[1] + k_[2] * c[2];
    return w > 0 ? m_(i) * w : 0.0;
  }
  // Probability of item i (0 for a zero-weight item).
  double pmf(size_t i) const { return weight(i) / total_; }
  // Cumulative probability of the items before i (1 for i = size()).
  double cdf(size_t i) const {
    if (i >= n_) return 1.0;
    const size_t b = i / kBlockItems;
    return top_.cdf(b) + offset_in_block(i) / total_;
  }
  // Starts loading what weight(i) reads (a prefetch; no effect on any result).
  void prefetch(size_t i) const { __builtin_prefetch(&leaves_[i]); }

  // Item for u in [0,1): the i whose interval [cdf(i), cdf(i) + pmf(i)) holds u (never a
  // zero-weight item). If u_rescaled is given, it receives (u - cdf(i)) / pmf(i) in [0,1).
  // Must not be called when empty().
  size_t sample(double u, double* u_rescaled = nullptr) const {
    const size_t b = top_.sample(u);
    double r = (u - top_.cdf(b)) * total_, acc = 0;
    const size_t g = in_block(b, r, acc);
    return in_group(g, r, acc, u_rescaled);
  }

  // Up to kMany points at once: out[j] = sample(u[j], &u_rescaled[j]) bit for bit, each level
  // done for all points before the next, with the next level's data prefetched, so that the
  // points' cache misses overlap instead of following one another.
  static constexpr size_t kMany = 64;
  void sample_many(const double* u, size_t n, size_t* out, double* u_rescaled) const {
    std::array<size_t, kMany> at;
    std::array<double, kMany> r, acc;
    for (size_t j = 0; j < n; ++j) {
      at[j] = top_.sample(u[j]);
      __builtin_prefetch(&groups_[at[j] * kGroup]);
      __builtin_prefetch(&groups_[std::min(groups_.size() - 1, at[j] * kGroup + kGroup - 1)]);
    }
    for (size_t j = 0; j < n; ++j) {
      r[j] = (u[j] - top_.cdf(at[j])) * total_;
      acc[j] = 0;
      at[j] = in_block(at[j], r[j], acc[j]);
      __builtin_prefetch(&leaves_[at[j] * kGroup]);
      __builtin_prefetch(&leaves_[std::min(n_ - 1, at[j] * kGroup + kGroup - 1)]);
    }
    for (size_t j = 0; j < n; ++j) out[j] = in_group(at[j], r[j], acc[j], u_rescaled ? &u_rescaled[j] : nullptr);
  }

  // Bytes held per item (columns and sums), for memory figures.
  double bytes_per_item() const {
    if (n_ == 0) return 0.0;
    const double bytes = static_cast<double>(leaves_.capacity() * sizeof(Leaf) +
                                             (groups_.capacity() + blocks_.capacity()) * sizeof(Sums)) +
                         top_.bytes_per_item() * static_cast<double>(blocks_.size());
    return bytes / static_cast<double>(n_);
  }

 private:
  struct Sums {
    double s[3] = {0, 0, 0};
  };
  double weight_of(const Sums& x) const {
    const double w = k_[0] * x.s[0] + k_[1] * x.s[1] + k_[2] * x.s[2];
    return w > 0 ? w : 0.0;
  }
  Sums group_sums(size_t g) const {
    Sums x;
    const size_t end = std::min(n_, (g + 1) * kGroup);
    for (size_t i = g * kGroup; i < end; ++i) {
      const Columns c = columns(i);
      if (c[0] == 0 && c[1] == 0 && c[2] == 0) continue;
      const double m = m_(i);
      for (int j = 0; j < 3; ++j) x.s[j] += m * c[j];
    }
    return x;
  }
  Sums block_sums(size_t b) const {
    Sums x;
    const size_t end = std::min(groups_.size(), (b + 1) * kGroup);
    for (size_t g = b * kGroup; g < end; ++g)
      for (int j = 0; j < 3; ++j) x.s[j] += groups_[g].s[j];
    return x;
  }
  // The member of a run of kGroup weights w (0 past the end) that the offset r falls in: the
  // first j with r < w_0 + ... + w_j (which has weight), found without a branch per member (the
  // answer is as good as random: an early exit would mispredict). acc receives the weights before
  // it, added in order. If rounding left r past the run's end, the last member with weight; -1 if
  // none has any.
  static int in_run(const std::array<double, kGroup>& w, double r, double& acc) {
    std::array<double, kGroup + 1> cum;
    cum[0] = 0;
    for (size_t j = 0; j < kGroup; ++j) cum[j + 1] = cum[j] + w[j];
    int before = 0;
    for (size_t j = 0; j < kGroup; ++j) before += cum[j + 1] <= r ? 1 : 0;
    if (before < static_cast<int>(kGroup)) {
      acc = cum[before];
      return before;
    }
    for (int j = static_cast<int>(kGroup) - 1; j >= 0; --j)
      if (w[j] > 0) {
        acc = cum[j];
        return j;
      }
    acc = 0;
    return -1;
  }
  // The group of block b that the offset r (from the block's start, unnormalised) falls in; acc
  // receives the weight of the block's groups before it.
  size_t in_block(size_t b, double r, double& acc) const {
    std::array<double, kGroup> w;
    const size_t first = b * kGroup, count = std::min(kGroup, groups_.size() - first);
    for (size_t j = 0; j < kGroup; ++j) w[j] = j < count ? weight_of(groups_[first + j]) : 0.0;
    const int j = in_run(w, r, acc);
    return first + static_cast<size_t>(std::max(0, j));  // (a block the top distribution picks has weight)
  }
  // The item of group g for the offset r, acc the weight of the block's groups before g.
  size_t in_group(size_t g, double r, double acc, double* u_rescaled) const {
    std::array<double, kGroup> w;
    const size_t first = g * kGroup, count = std::min(kGroup, n_ - first);
    for (size_t j = 0; j < kGroup; ++j) w[j] = j < count ? weight(first + j) : 0.0;
    double before = 0;
    const int j = in_run(w, r - acc, before);
    size_t found;
    double w_found, acc_found;
    if (j >= 0) {
      found = first + static_cast<size_t>(j);
      w_found = w[j];
      acc_found = acc + before;
    } else {  // only if the sums and the weights disagree by rounding
      found = nearest_positive(first);
      w_found = weight(found);
      acc_found = offset_in_block(found);
      r = std::clamp(r, acc_found, acc_found + w_found);
    }
    if (u_rescaled) *u_rescaled = std::clamp((r - acc_found) / w_found, 0.0, std::nextafter(1.0, 0.0));
    return found;
  }
  // The weight before item i in its block, as sample() adds it up: the groups before i's, then
  // the items before i in its group.
  double offset_in_block(size_t i) const {
    const size_t g_end = i / kGroup;
    double acc = 0;
    for (size_t g = (i / kBlockItems) * kGroup; g < g_end; ++g) acc += weight_of(groups_[g]);
    double before = 0;
    for (size_t j = g_end * kGroup; j < i; ++j) before += weight(j);
    return acc + before;
  }
  // The nearest item with weight to item i (before it first).
  size_t nearest_positive(size_t i) const {
    for (size_t j = std::min(i + 1, n_); j-- > 0;)
      if (weight(j) > 0) return j;
    for (size_t j = i + 1; j < n_; ++j)
      if (weight(j) > 0) return j;
    return 0;
  }

  Multiplier m_{};
  size_t n_ = 0;
  using Leaf = std::array<uint16_t, 3>;
  std::vector<Leaf> leaves_;
  std::vector<Sums> groups_, blocks_;
  Distribution1D top_;  // over the blocks, weights k · S_block
  std::array<double, 3> k_ = {1, 1, 1};
  double total_ = 0;
};

}  // namespace metrolux
