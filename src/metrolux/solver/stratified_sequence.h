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
    const uint32_t i = (n & ~(kBlock - 1)) | shuffle(n & (kBlock - 1), seeds_[stream][0] ^ (n >> kBlockBits));
    std::array<double, D> p{};
    for (int j = 0; j < D; ++j) p[j] = owen_sobol_double(i, j, seeds_[stream][j]);
    return p;
  }

  // Draws made from `stream` so far.
  uint32_t drawn(Stream stream) const { return index_[stream]; }

 private:
  std::array<std::array<uint32_t, kSobolDimensions>, kStreams> seeds_{};
  // A bijection of [0, kBlock) keyed by `key`: rounds of an odd multiplication, a xorshift and an
  // addition, each invertible modulo 2^kBlockBits.
  static uint32_t shuffle(uint32_t x, uint32_t key) {
    constexpr uint32_t mask = kBlock - 1;
    const uint64_t k = splitmix64(key);
    for (int r = 0; r < 3; ++r) {
      x = (x * (static_cast<uint32_t>(k >> (20 * r)) | 1u)) & mask;
      x ^= x >> 9;
      x = (x + static_cast<uint32_t>(k >> (20 * r + 3))) & mask;
      x ^= x >> 7;
    }
    return x;
  }

  std::array<uint32_t, kStreams> index_{};
};

}  // namespace metrolux
