#pragma once
// The first kSobolDimensions dimensions of the Sobol sequence, Owen-scrambled by a hash (Burley
// 2020, "Practical hash-based Owen scrambling", with Vegdahl's improved hash of the reversed
// bits). Coordinate j of point i of the unscrambled sequence is C_j * bits(i) over GF(2), C_0
// the bit reversal and C_j (j >= 1) the generator matrix of the direction numbers of Joe & Kuo
// (2008, new-joe-kuo-6.21201, their dimensions 2-6; C_1 is Pascal's matrix mod 2). Every
// single coordinate is a (0,1)-sequence: any 2^k consecutive points from a multiple of 2^k have
// one point in each interval of length 2^-k. Dimensions 0 and 1 form a (0,2)-sequence: such a
// block has exactly one point in every elementary interval of area 2^-k (every 1/2^a x 1/2^b box,
// a + b = k); dimensions 0-3 form a (3,4)-sequence (every box of volume 2^(3-k) holds 8 points),
// dimensions 0-4 a (5,5)-sequence. Every prefix is well spread.
// The nested uniform scramble (a random permutation of each subinterval's halves, decided by a
// hash of the bits above it and a seed) keeps these strata and makes every point uniform in
// [0,1)^2 (an estimator fed the points stays unbiased); different seeds give independent
// scrambles. Each coordinate has its own seed.
#include <array>
#include <cstdint>

namespace metrolux {

namespace sobol_detail {

constexpr uint32_t reverse_bits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

// An Owen scramble of the bit-reversed value: each bit is flipped depending only on the bits
// below it (the reversed value's higher digits), as the nested uniform scramble requires.
constexpr uint32_t owen_permutation_reversed(uint32_t x, uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

}  // namespace sobol_detail

inline constexpr int kSobolDimensions = 6;

namespace sobol_detail {

// A primitive polynomial of degree s with inner coefficients a and initial direction numbers m.
struct Primitive {
  int s;
  uint32_t a;
  std::array<uint32_t, 4> m;
};
// Joe & Kuo's dimensions 2-6 (our 1-5).
constexpr std::array<Primitive, kSobolDimensions - 1> kPrimitives = {
    {{1, 0, {1, 0, 0, 0}}, {2, 1, {1, 3, 0, 0}}, {3, 1, {1, 3, 1, 0}}, {3, 2, {1, 1, 1, 0}}, {4, 1, {1, 1, 3, 3}}}};

// The 32 direction numbers v_k (k = 0 for the lowest index bit) of one primitive polynomial.
constexpr std::array<uint32_t, 32> direction_numbers(const Primitive& p) {
  std::array<uint32_t, 32> v{};
  for (int k = 0; k < 32; ++k) {
    if (k < p.s) {
      v[k] = p.m[k] << (31 - k);
      continue;
    }
    v[k] = v[k - p.s] ^ (v[k - p.s] >> p.s);
    for (int l = 1; l < p.s; ++l)
      if ((p.a >> (p.s - 1 - l)) & 1u) v[k] ^= v[k - l];
  }
  return v;
}

constexpr std::array<std::array<uint32_t, 32>, kSobolDimensions - 1> kDirections = [] {
  std::array<std::array<uint32_t, 32>, kSobolDimensions - 1> d{};
  for (int j = 0; j < kSobolDimensions - 1; ++j) d[j] = direction_numbers(kPrimitives[j]);
  return d;
}();

// The generator matrices by bytes of the index: kByteColumns[j - 1][b][x] is the XOR of the
// direction numbers v_{8b+k} of dimension j over the set bits k of the byte x, so that a
// coordinate is four table reads instead of a loop with a data-dependent branch per index bit
// (the loop's mispredictions were most of a stratified independent step's sequence cost).
using ByteColumns = std::array<std::array<std::array<uint32_t, 256>, 4>, kSobolDimensions - 1>;
constexpr ByteColumns kByteColumns = [] {
  ByteColumns t{};
  for (int j = 0; j < kSobolDimensions - 1; ++j)
    for (int b = 0; b < 4; ++b)
      for (uint32_t x = 0; x < 256; ++x) {
        uint32_t r = 0;
        for (int k = 0; k < 8; ++k)
          if ((x >> k) & 1u) r ^= kDirections[j][8 * b + k];
        t[j][b][x] = r;
      }
  return t;
}();

}  // namespace sobol_detail

// Unscrambled Sobol coordinate `dimension` (0 <= dimension < kSobolDimensions) of point `index`
// as a 32-bit fraction: C_j * bits(index) over GF(2).
constexpr uint32_t sobol_bits(uint32_t index, int dimension) {
  if (dimension == 0) return sobol_detail::reverse_bits(index);
  const auto& t = sobol_detail::kByteColumns[dimension - 1];
  return t[0][index & 0xffu] ^ t[1][(index >> 8) & 0xffu] ^ t[2][(index >> 16) & 0xffu] ^ t[3][index >> 24];
}

// The nested uniform (Owen) scramble of a 32-bit fraction with `seed`.
constexpr uint32_t owen_scramble(uint32_t x, uint32_t seed) {
  using namespace sobol_detail;
  return reverse_bits(owen_permutation_reversed(reverse_bits(x), seed));
}

// Point `index` of the Owen-scrambled 2D Sobol sequence, coordinate j scrambled with seeds[j];
// each coordinate in [0,1) (24 bits).
inline std::array<float, 2> owen_sobol_2d(uint32_t index, const std::array<uint32_t, 2>& seeds) {
  std::array<float, 2> p{};
  for (int j = 0; j < 2; ++j) p[j] = static_cast<float>(owen_scramble(sobol_bits(index, j), seeds[j]) >> 8) * 0x1p-24f;
  return p;
}

// splitmix64 (Steele et al. 2014): the step and finaliser, a well-mixed 64-bit hash of x.
constexpr uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Coordinate `dimension` of point `index` of the Owen-scrambled sequence with `seed`, as a double
// in [0, 1): the scrambled 32-bit fraction, its 21 lower bits filled from a hash of (index, seed)
// so that over seeds the point is uniform to double precision (53 bits).
inline double owen_sobol_double(uint32_t index, int dimension, uint32_t seed) {
  const uint64_t h = splitmix64(static_cast<uint64_t>(seed) << 32 | index);
  const uint64_t bits = static_cast<uint64_t>(owen_scramble(sobol_bits(index, dimension), seed)) << 21 | (h >> 43);
  return static_cast<double>(bits) * 0x1p-53;
}

}  // namespace metrolux
