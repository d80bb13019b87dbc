#pragma once
// A vector that grows by fixed-size chunks: push_back never moves what is already stored, so
// growing it never holds the old and the new storage at once (a std::vector that doubles peaks at
// three times its size while it copies) and element references stay valid. Indexing costs one
// load more (the chunk's pointer, from a small table that stays in cache). What the solver keeps
// per reached side (solver/radiance_state.h, solver/deposit_fold.h) lives in these.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace metrolux {

template <class T>
class ChunkedVector {
 public:
  ChunkedVector() = default;
  // For at most about max_size elements: chunks of max_size/64, a power of two in [64, 65536], so
  // that a small container wastes little and a large one has a short chunk table.
  explicit ChunkedVector(size_t max_size) {
    while (log2_ < 16 && (size_t{1} << log2_) * 64 < max_size) ++log2_;
  }
  ChunkedVector(const ChunkedVector& o) { *this = o; }
  ChunkedVector& operator=(const ChunkedVector& o) {
    if (this == &o) return *this;
    clear();
    log2_ = o.log2_;
    for (size_t c = 0; c < o.chunks_.size(); ++c) {
      chunks_.push_back(std::make_unique<T[]>(chunk()));
      const size_t n = std::min(chunk(), o.size_ - c * chunk());
      for (size_t i = 0; i < n; ++i) chunks_.back()[i] = o.chunks_[c][i];
    }
    size_ = o.size_;
    return *this;
  }
  ChunkedVector(ChunkedVector&&) noexcept = default;
  ChunkedVector& operator=(ChunkedVector&&) noexcept = default;

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  T& operator[](size_t i) { return chunks_[i >> log2_][i & (chunk() - 1)]; }
  const T& operator[](size_t i) const { return chunks_[i >> log2_][i & (chunk() - 1)]; }

  // Appends v; returns its index.
  size_t push_back(const T& v) {
    if (size_ == chunks_.size() * chunk()) chunks_.push_back(std::make_unique<T[]>(chunk()));
    (*this)[size_] = v;
    return size_++;
  }
  // Grows to n elements, the new ones value-initialised (never shrinks).
  void grow_to(size_t n) {
    while (size_ < n) push_back(T{});
  }
  // Reorders in place to v'[j] = v[order[j]] for j < order.size() (and that many elements), in
  // chunks of the same size; the old storage is freed once the new is filled.
  void permute(std::span<const uint32_t> order) {
    if (empty()) return;
    ChunkedVector out;
    out.log2_ = log2_;
    for (uint32_t k : order) out.push_back((*this)[k]);
    *this = std::move(out);
  }
  void clear() {
    chunks_.clear();
    size_ = 0;
  }
  // Bytes allocated: whole chunks and the chunk table.
  size_t capacity_bytes() const { return chunks_.size() * chunk() * sizeof(T) + chunks_.capacity() * sizeof(void*); }

 private:
  size_t chunk() const { return size_t{1} << log2_; }
  std::vector<std::unique_ptr<T[]>> chunks_;
  size_t log2_ = 6;
  size_t size_ = 0;
};

}  // namespace metrolux
