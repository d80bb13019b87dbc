#pragma once
// A discrete distribution over N items whose weights are linear in three per-item columns with
// global coefficients, kept in a tree so that changing one item costs O(log N) and sampling costs
// O(log N) (docs/DESIGN.md §7.3, "The distributions"):
//
//     w_i = m_i * max(0, k0 c_i0 + k1 c_i1 + k2 c_i2)
//
// The columns c_i (three floats per item) are what changes per item (set/update); the
// coefficients k (set_coefficients) change all weights at once in O(1); the multiplier m_i >= 0
// is a fixed function of the item (the Multiplier functor, evaluated where needed: its value is
// part of the tree, so a new one needs rebuild()). The solver keeps its source sides by power
// this way (columns: emission, per-unit-b and absolute sums; coefficients 1, b̄/n, 1/n: the global
// factors applied at read time, so an iteration changes only the sides it touched) and its
// receivers the same way with the complement as the multiplier.
//
// Layout: the items in blocks of kBlock; a binary tree (heap order, root 1) over the blocks,
// padded to a power of two, whose nodes hold the three sums of m_i c_ij below them in double,
// each node recomputed from its two children (never updated by differences, so an emptied
// subtree is exactly zero and nothing drifts). sample() walks down comparing the target u * total
// against the running sum of the left subtrees, then scans the block; cdf(i) adds the same terms
// in the same order, so sample's interval of item i is [cdf(i), cdf(i) + pmf(i)) bit for bit up to
// the last rounding of the two products (the coefficient sums). Items keep their index order (the
// solver's sides are in Morton order: nearby u pick nearby sides).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace metrolux {

struct UnitMultiplier {
  double operator()(size_t) const { return 1.0; }
};

template <class Multiplier = UnitMultiplier>
class WeightTree {
 public:
  static constexpr size_t kBlock = 8;
  using Columns = std::array<float, 3>;

  WeightTree() = default;
  // n items with all columns 0 and the multiplier m; coefficients (1, 1, 1).
  void reset(size_t n, Multiplier m = Multiplier{}) {
    m_ = m;
    n_ = n;
    leaves_.assign(n, Columns{0, 0, 0});
    const size_t blocks = std::max<size_t>(1, (n + kBlock - 1) / kBlock);
    p_ = 1;
    depth_ = 0;
    while (p_ < blocks) {
      p_ *= 2;
      ++depth_;
    }
    nodes_.assign(2 * p_, Node{});
    total_ = 0;
  }

  size_t size() const { return n_; }

  // Sets item i's columns without touching the tree (then rebuild()): a full refill.
  void set_columns(size_t i, const Columns& c) { leaves_[i] = c; }
  // Sets item i's columns and recomputes its block and the block's ancestors (O(kBlock + log N)).
  void update(size_t i, const Columns& c) {
    leaves_[i] = c;
    size_t node = p_ + i / kBlock;
    nodes_[node] = block_sums(i / kBlock);
    for (node /= 2; node >= 1; node /= 2) nodes_[node] = nodes_[2 * node] + nodes_[2 * node + 1];
    total_ = node_weight(1);
  }
  const Columns& columns(size_t i) const { return leaves_[i]; }

  // A new multiplier (m_i of every item), then every block sum and node recomputed from the
  // columns (O(N)).
  void set_multiplier(Multiplier m) {
    m_ = m;
    rebuild();
  }
  const Multiplier& multiplier() const { return m_; }
  void rebuild() {
    for (size_t b = 0; b < p_; ++b) nodes_[p_ + b] = b * kBlock < n_ ? block_sums(b) : Node{};
    for (size_t node = p_ - 1; node >= 1; --node) nodes_[node] = nodes_[2 * node] + nodes_[2 * node + 1];
    total_ = node_weight(1);
  }

  void set_coefficients(double k0, double k1, double k2) {
    k_ = {k0, k1, k2};
    total_ = node_weight(1);
  }

  // Σ_i m_i c_ij: the column sums with the multiplier (the root's), exactly as the tree holds them.
  std::array<double, 3> column_sums() const { return {nodes_[1].s[0], nodes_[1].s[1], nodes_[1].s[2]}; }
  double total() const { return total_; }  // sum of the weights
  bool empty() const { return !(total_ > 0); }

  // Item i's weight w_i.
  double weight(size_t i) const {
    const Columns& c = leaves_[i];
    const double w = k_[0] * c[0] + k_[1] * c[1] + k_[2] * c[2];
    return w > 0 ? m_(i) * w : 0.0;
  }
  // Probability of item i (0 for a zero-weight item).
  double pmf(size_t i) const { return weight(i) / total_; }
  // Cumulative probability of the items before i (1 for i = size()).
  double cdf(size_t i) const { return i >= n_ ? 1.0 : prefix(i) / total_; }
  // Starts loading what weight(i) reads (a prefetch; no effect on any result).
  void prefetch(size_t i) const { __builtin_prefetch(&leaves_[i]); }

  // Item for u in [0,1): the i whose interval [cdf(i), cdf(i) + pmf(i)) holds u (never a
  // zero-weight item). If u_rescaled is given, it receives (u - cdf(i)) / pmf(i) in [0,1).
  // Must not be called when empty().
  size_t sample(double u, double* u_rescaled = nullptr) const {
    const double target = u * total_;
    size_t node = 1;
    double acc = 0;
    while (node < p_) step(node, acc, target);
    return in_block(node - p_, target, acc, u_rescaled);
  }

  // Up to kMany points at once: out[j] = sample(u[j], &u_rescaled[j]) bit for bit, the walks down
  // the tree taken a level at a time together with the next level's nodes prefetched, so that
  // the points' cache misses overlap instead of following one another.
  static constexpr size_t kMany = 64;
  void sample_many(const double* u, size_t n, size_t* out, double* u_rescaled) const {
    std::array<size_t, kMany> node;
    std::array<double, kMany> acc, target;
    for (size_t j = 0; j < n; ++j) {
      target[j] = u[j] * total_;
      node[j] = 1;
      acc[j] = 0;
    }
    for (int level = 0; level < depth_; ++level)
      for (size_t j = 0; j < n; ++j) {
        step(node[j], acc[j], target[j]);
        if (node[j] < p_) __builtin_prefetch(&nodes_[2 * node[j]]);
        else __builtin_prefetch(&leaves_[std::min(n_ - 1, (node[j] - p_) * kBlock)]);
      }
    for (size_t j = 0; j < n; ++j) out[j] = in_block(node[j] - p_, target[j], acc[j], u_rescaled ? &u_rescaled[j] : nullptr);
  }

  // Bytes held per item (columns and tree), for memory figures.
  double bytes_per_item() const {
    return n_ > 0 ? static_cast<double>(leaves_.capacity() * sizeof(Columns) + nodes_.capacity() * sizeof(Node)) /
                        static_cast<double>(n_)
                  : 0.0;
  }

 private:
  struct Node {
    double s[3] = {0, 0, 0};
    Node operator+(const Node& o) const { return Node{{s[0] + o.s[0], s[1] + o.s[1], s[2] + o.s[2]}}; }
  };
  // One level down toward the target (sample's walk).
  // Without a branch (the direction is as good as random: a branch would mispredict half the
  // time); adding 0 leaves acc as it is, so this is prefix()'s sum term for term.
  void step(size_t& node, double& acc, double target) const {
    const size_t l = 2 * node;
    const double wl = node_weight(l);
    const bool right = !(target < acc + wl);
    acc += right ? wl : 0.0;
    node = l + static_cast<size_t>(right);
  }
  // The end of sample's walk: the item of `block` the target falls in, acc the sum before the block.
  size_t in_block(size_t block, double target, double acc, double* u_rescaled) const {
    size_t found = SIZE_MAX;
    double w_found = 0, acc_found = 0;
    const size_t end = std::min(n_, (block + 1) * kBlock);
    for (size_t i = block * kBlock; i < end; ++i) {
      const double w = weight(i);
      if (!(w > 0)) continue;
      found = i;
      w_found = w;
      acc_found = acc;
      if (target < acc + w) break;
      acc += w;  // (the last positive item keeps u if rounding left u past the block)
    }
    if (found == SIZE_MAX) {  // rounding led into an empty block: the nearest item with weight
      found = nearest_positive(block);
      w_found = weight(found);
      acc_found = prefix(found);
    }
    if (u_rescaled) *u_rescaled = std::clamp((target - acc_found) / w_found, 0.0, std::nextafter(1.0, 0.0));
    return found;
  }
  double node_weight(size_t node) const {
    const Node& x = nodes_[node];
    const double w = k_[0] * x.s[0] + k_[1] * x.s[1] + k_[2] * x.s[2];
    return w > 0 ? w : 0.0;
  }
  Node block_sums(size_t block) const {
    Node x;
    const size_t end = std::min(n_, (block + 1) * kBlock);
    for (size_t i = block * kBlock; i < end; ++i) {
      const Columns& c = leaves_[i];
      if (c[0] == 0 && c[1] == 0 && c[2] == 0) continue;
      const double m = m_(i);
      for (int j = 0; j < 3; ++j) x.s[j] += m * c[j];
    }
    return x;
  }
  // The running sum sample() holds when it reaches item i: the left subtrees on the way down,
  // then the block's items before i, the same terms in the same order.
  double prefix(size_t i) const {
    const size_t block = i / kBlock;
    size_t node = 1;
    double acc = 0;
    for (int level = depth_ - 1; level >= 0; --level) {
      const size_t l = 2 * node;
      if ((block >> level) & 1) {
        acc += node_weight(l);
        node = l + 1;
      } else {
        node = l;
      }
    }
    for (size_t j = block * kBlock; j < i; ++j) {
      const double w = weight(j);
      if (w > 0) acc += w;
    }
    return acc;
  }
  // The last item with weight in the blocks up to `block`, else the first after it.
  size_t nearest_positive(size_t block) const {
    for (size_t b = block + 1; b-- > 0;)
      if (node_weight(p_ + b) > 0)
        for (size_t i = std::min(n_, (b + 1) * kBlock); i-- > b * kBlock;)
          if (weight(i) > 0) return i;
    for (size_t i = (block + 1) * kBlock; i < n_; ++i)
      if (weight(i) > 0) return i;
    return 0;
  }

  Multiplier m_{};
  size_t n_ = 0, p_ = 1;
  int depth_ = 0;
  std::vector<Columns> leaves_;
  std::vector<Node> nodes_ = std::vector<Node>(2);
  std::array<double, 3> k_ = {1, 1, 1};
  double total_ = 0;
};

}  // namespace metrolux
