#pragma once
// The numbers of one chain's independent steps, stratified (docs/DESIGN.md §6.6): randomised
// quasi-Monte Carlo in place of the chain's pseudo-random stream. Each stream (the technique
// choice, the uniform points of U, the connections' and the gathering steps' numbers) is its own
// Owen-scrambled Sobol sequence (math/sobol.h), consumed block by block in a shuffled order
// (below). Every point is uniform in [0,1)^D over the scramble (so deposits and the estimate of
// b fed by it stay unbiased), while the points a stream gives are stratified against each other
// (each full block of 2^17 draws fills every 1D stratum of width 2^-17 in every coordinate, and
// the elementary boxes of the first two). Streams and coordinates have independent scrambles,
// all derived from one 64-bit seed: a chain draws it from its own Rng at its first stratified
// iteration and continues the sequence over the later ones, so the points are a deterministic
// function of (seed, chain).
#include "metrolux/math/sobol.h"

#include <array>
#include <cstddef>
#include <cstdint>

namespace metrolux {

class StratifiedSequence {
 public:
  enum Stream { kChoice, kUniform, kConnection, kGathering, kStreams };

  StratifiedSequence() = default;
  // Every stream at index 0, scrambled by `seed`; sequences with different seeds are independent.
  explicit StratifiedSequence(uint64_t seed) {
    for (int s = 0; s < kStreams; ++s)
      for (int j = 0; j < kSobolDimensions; ++j)
        seeds_[s][j] = static_cast<uint32_t>(splitmix64(seed + static_cast<uint64_t>(s * kSobolDimensions + j)) >> 32);
  }

  // Points of a stream are consumed in blocks of kBlock: the n-th draw is Sobol point
  // (n's block) + shuffle(n's position in it), shuffle a pseudo-random bijection of the block
  // drawn from the seed and the block number. A full block is a net (stratified as any aligned
  // block of 2^17 Sobol points); consumed in shuffled order, consecutive draws are no more related
  // than two random points of it, which the chain's accept/reject needs (in Sobol order each
  // point is the previous one mirrored into the other half of every coordinate, and the chain's
  // state distribution moved by 5-9%, tests/solver/metropolis_chain_test.cpp).
  static constexpr int kBlockBits = 17;
  static constexpr uint32_t kBlock = 1u << kBlockBits;

  // The next point of `stream`: its first D coordinates (D <= kSobolDimensions), each in [0, 1)
  // (math/sobol.h owen_sobol_double). The index wraps after 2^32 draws of one stream.
  template <int D>
  std::array<double, D> next(Stream stream) {
    static_assert(D >= 1 && D <= kSobolDimensions);
    const uint32_t n = index_[stream]++;
    // The shuffle's key of n's block, hashed at the block's first draw.
    if ((n & (kBlock - 1)) == 0) key_[stream] = shuffle_key(seeds_[stream][0] ^ (n >> kBlockBits));
    const uint32_t i = (n & ~(kBlock - 1)) | shuffle(n & (kBlock - 1), key_[stream]);
    std::array<double, D> p{};
    for (int j = 0; j < D; ++j) p[j] = coordinate(i, j, seeds_[stream][j]);
    return p;
  }

  // owen_sobol_double(index, dimension, seed) (math/sobol.h), bit for bit, with fewer steps: the
  // scramble works on the reversed bits, which are the index itself for dimension 0 (C_0 is the
  // bit reversal) and XORs of reversed direction numbers for the others (kReversedColumns).
  static double coordinate(uint32_t index, int dimension, uint32_t seed) {
    using namespace sobol_detail;
    const uint32_t reversed = dimension == 0 ? index : reversed_sobol_bits(index, dimension);
    const uint64_t h = splitmix64(static_cast<uint64_t>(seed) << 32 | index);
    const uint64_t bits =
        static_cast<uint64_t>(reverse_bits(owen_permutation_reversed(reversed, seed))) << 21 | (h >> 43);
    return static_cast<double>(bits) * 0x1p-53;
  }

  // Draws made from `stream` so far.
  uint32_t drawn(Stream stream) const { return index_[stream]; }

 private:
  std::array<std::array<uint32_t, kSobolDimensions>, kStreams> seeds_{};
  // The shuffle's key of a block: a hash of the stream's first seed and the block number.
  static uint64_t shuffle_key(uint32_t key) { return splitmix64(key); }
  // A bijection of [0, kBlock) keyed by k (shuffle_key): rounds of an odd multiplication, a
  // xorshift and an addition, each invertible modulo 2^kBlockBits.
  static uint32_t shuffle(uint32_t x, uint64_t k) {
    constexpr uint32_t mask = kBlock - 1;
    for (int r = 0; r < 3; ++r) {
      x = (x * (static_cast<uint32_t>(k >> (20 * r)) | 1u)) & mask;
      x ^= x >> 9;
      x = (x + static_cast<uint32_t>(k >> (20 * r + 3))) & mask;
      x ^= x >> 7;
    }
    return x;
  }

  // The reversed generator matrices by bytes (dimensions 1 and up): reverse_bits of
  // sobol_detail::kByteColumns, so that reverse_bits(sobol_bits(i, j)) is four table reads.
  using ReversedColumns = sobol_detail::ByteColumns;
  static constexpr ReversedColumns kReversedColumns = [] {
    ReversedColumns t{};
    for (size_t j = 0; j < t.size(); ++j)
      for (size_t b = 0; b < 4; ++b)
        for (size_t x = 0; x < 256; ++x) t[j][b][x] = sobol_detail::reverse_bits(sobol_detail::kByteColumns[j][b][x]);
    return t;
  }();
  static uint32_t reversed_sobol_bits(uint32_t index, int dimension) {
    const auto& t = kReversedColumns[static_cast<size_t>(dimension - 1)];
    return t[0][index & 0xffu] ^ t[1][(index >> 8) & 0xffu] ^ t[2][(index >> 16) & 0xffu] ^ t[3][index >> 24];
  }

  std::array<uint32_t, kStreams> index_{};
  std::array<uint64_t, kStreams> key_{};  // the shuffle key of each stream's current block
};

}  // namespace metrolux
