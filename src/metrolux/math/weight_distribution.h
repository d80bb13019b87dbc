#pragma once
// A discrete distribution over N items kept in one of two forms, and the choice between them
// (docs/DESIGN.md §7.3, "Flat or tree"):
//
//  - flat: a Distribution1D (prefix sum and guide table) of weights the caller computes for every
//    item at every build: O(N) a build, the cheapest sample (one guide-table load and a short
//    binary search);
//  - tree: a WeightTree (math/weight_tree.h) of three columns per item with global coefficients,
//    updated per changed item: O(changed + N/64) a build, a dearer sample (three levels).
//
// The solver's source and receiver distributions are both built this way (solver/basic_method.h,
// solver/connection.h). use_tree(items, changed) is the choice, made afresh at every build: the
// tree pays only when there are many items and a build changes few of them; below the threshold
// (or when a build changes a large fraction of the items anyway) the flat form's cheaper sample
// wins, and it is the one the solver used before the tree (the same bits from the same weights).
// Whichever form is in use, every query below (sample, sample_many, pmf, cdf) answers for it, so
// the estimators, which divide by pmf, are exact either way. Switching form frees the other's
// storage (a tree that is switched back to must be rebuilt from all items: tree_is_new()).
#include "metrolux/math/distribution.h"
#include "metrolux/math/weight_tree.h"

#include <cstddef>
#include <span>
#include <utility>

namespace metrolux {

template <class Multiplier = UnitMultiplier>
class WeightDistribution {
 public:
  using Tree = WeightTree<Multiplier>;
  using Columns = typename Tree::Columns;
  static constexpr size_t kMany = Tree::kMany;

  // The tree form needs at least kTreeMinItems items, and a build that changes fewer than
  // items / kTreeChangedFraction of them (measured, docs/RESULTS.md "The lazy update").
  static constexpr size_t kTreeMinItems = 1000000;
  static constexpr size_t kTreeChangedFraction = 4;
  // Whether a build of `items` items of which `changed` changed since the last one should use the
  // tree (true) or the flat CDF (false).
  static bool use_tree(size_t items, size_t changed) {
    return items >= kTreeMinItems && changed * kTreeChangedFraction < items;
  }

  bool is_tree() const { return tree_mode_; }

  // --- Flat builds: the caller writes every item's weight into the span (from any threads),
  // then calls end_flat (Distribution1D::begin_build / end_build). Frees the tree.
  std::span<double> begin_flat(size_t n) {
    if (tree_.size() > 0) tree_ = Tree{};
    tree_mode_ = false;
    return flat_.begin_build(n);
  }
  void end_flat() { flat_.end_build(); }
  template <class WeightOf>
  void end_flat(WeightOf weight_of) {
    flat_.end_build(weight_of);
  }

  // --- Tree builds: the tree to update (WeightTree's reset/update/set_coefficients...). Frees
  // the flat CDF. tree_is_new() is true when the tree was not the form of the last build (its
  // items are stale: the caller must fill every item, WeightTree::reset).
  Tree& begin_tree() {
    tree_is_new_ = !tree_mode_;
    if (!tree_mode_) flat_ = Distribution1D{};
    tree_mode_ = true;
    return tree_;
  }
  bool tree_is_new() const { return tree_is_new_; }
  // The tree as it is (its columns and multiplier: only meaningful while is_tree()).
  const Tree& tree() const { return tree_; }

  // --- Queries, for whichever form the last build used.
  size_t size() const { return tree_mode_ ? tree_.size() : flat_.size(); }
  double total() const { return tree_mode_ ? tree_.total() : flat_.total(); }
  bool empty() const { return tree_mode_ ? tree_.empty() : flat_.empty(); }
  double pmf(size_t i) const { return tree_mode_ ? tree_.pmf(i) : flat_.pmf(i); }
  // Cumulative probability of the items before i (1 for i = size()).
  double cdf(size_t i) const { return tree_mode_ ? tree_.cdf(i) : flat_.cdf(i); }
  void prefetch(size_t i) const { tree_mode_ ? tree_.prefetch(i) : flat_.prefetch(i); }
  // The item whose interval [cdf(i), cdf(i) + pmf(i)) holds u (never a zero-weight one), and
  // optionally (u - cdf(i)) / pmf(i) in [0,1). Must not be called when empty().
  size_t sample(double u, double* u_rescaled = nullptr) const {
    return tree_mode_ ? tree_.sample(u, u_rescaled) : flat_.sample(u, u_rescaled);
  }
  // Up to kMany points: out[j] = sample(u[j], &u_rescaled[j]) bit for bit (u_rescaled may be
  // null); the tree does each level for all points together (WeightTree::sample_many).
  void sample_many(const double* u, size_t n, size_t* out, double* u_rescaled) const {
    if (tree_mode_) return tree_.sample_many(u, n, out, u_rescaled);
    for (size_t j = 0; j < n; ++j) out[j] = flat_.sample(u[j], u_rescaled ? &u_rescaled[j] : nullptr);
  }
  // Bytes held per item (both forms' storage, one of them empty), for memory figures.
  double bytes_per_item() const { return tree_.bytes_per_item() + flat_.bytes_per_item(); }

 private:
  Distribution1D flat_;
  Tree tree_;
  bool tree_mode_ = false;
  bool tree_is_new_ = true;
};

}  // namespace metrolux
