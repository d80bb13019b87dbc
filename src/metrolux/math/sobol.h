#pragma once
// The first two dimensions of the Sobol sequence (a (0,2)-sequence in base 2), Owen-scrambled by
// a hash (Burley 2020, "Practical hash-based Owen scrambling", with Vegdahl's improved hash of
// the reversed bits). Point i of the unscrambled sequence is
//
//   x_i = C0 * bits(i),  y_i = C1 * bits(i)   (over GF(2); C0 the bit reversal, C1 Pascal's
//                                             matrix mod 2: the Sobol direction numbers of x+1)
//
// so for every n = 2^k, any 2^k consecutive points from a multiple of 2^k have exactly one point
// in every elementary interval of area 2^-k (every 1/2^a x 1/2^b box, a + b = k): stratified in
// each coordinate into n strata and in 2D for every aspect ratio, and every prefix well spread.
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

// Unscrambled Sobol coordinates of point `index` as 32-bit fractions (dimension 0 and 1).
constexpr uint32_t sobol_bits(uint32_t index, int dimension) {
  uint32_t r = 0;
  if (dimension == 0) return sobol_detail::reverse_bits(index);
  for (uint32_t v = 1u << 31; index != 0; index >>= 1, v ^= v >> 1)
    if (index & 1u) r ^= v;
  return r;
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

}  // namespace metrolux
