#pragma once
// Disjoint sets (union-find) over 0..n-1 with path halving. unite() makes the smaller root the
// root of the union, so the partition and every find() result depend only on the sequence of
// unite() calls: deterministic, whatever the container's history.
#include <cstdint>
#include <numeric>
#include <vector>

namespace metrolux {

class DisjointSets {
 public:
  DisjointSets() = default;
  explicit DisjointSets(uint32_t n) { reset(n); }
  // n singletons (reuses the storage).
  void reset(uint32_t n) {
    parent_.resize(n);
    std::iota(parent_.begin(), parent_.end(), 0u);
  }
  // The root of x's set.
  uint32_t find(uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  // Joins the sets of a and b.
  void unite(uint32_t a, uint32_t b) {
    const uint32_t ra = find(a), rb = find(b);
    if (ra < rb)
      parent_[rb] = ra;
    else if (rb < ra)
      parent_[ra] = rb;
  }

 private:
  std::vector<uint32_t> parent_;
};

}  // namespace metrolux
