#pragma once
// Kronecker (additive recurrence) low-discrepancy sequences in D = 1..3 dimensions, with a
// Cranley-Patterson rotation (Roberts 2018, "the unreasonable effectiveness of quasirandom
// sequences": the R_D sequences). Point i is
//
//   x_i,j = frac(shift_j + i * alpha_j),   alpha_j = phi_D^-(j+1),   phi_D^(D+1) = phi_D + 1
//
// (phi_1 the golden ratio, phi_2 = 1.3247 the plastic number, phi_3 = 1.2207). Any prefix of
// the sequence is well spread (no power-of-two counts needed), so a pixel can draw its samples
// pass after pass. With a shift uniform in [0,1)^D every point is itself uniform in [0,1)^D
// (frac(u + c) is uniform for uniform u): an estimator fed these points stays unbiased, while
// the points of one sequence are stratified against each other (render/film.h PixelSequence).
#include <array>
#include <cmath>
#include <cstdint>

namespace metrolux {

template <int D>
struct Kronecker {
  static_assert(D >= 1 && D <= 3);
  // alpha_j = phi_D^-(j+1), phi_D the positive root of x^(D+1) = x + 1.
  static constexpr std::array<double, 3> alpha() {
    if constexpr (D == 1) return {0.6180339887498949, 0, 0};
    if constexpr (D == 2) return {0.7548776662466927, 0.5698402909980532, 0};
    return {0.8191725133961645, 0.6710436067037893, 0.5497004779019703};
  }

  // Point `index` with the rotation `shift` (each in [0,1)); every coordinate in [0,1).
  static std::array<float, D> point(uint64_t index, const std::array<float, D>& shift) {
    constexpr std::array<double, 3> a = alpha();
    std::array<float, D> x{};
    // index * alpha in double keeps ~2^-20 resolution up to index ~ 2^32.
    const double i = static_cast<double>(index);
    for (int j = 0; j < D; ++j) {
      double v = static_cast<double>(shift[j]) + i * a[j];
      v -= std::floor(v);
      x[j] = std::min(static_cast<float>(v), 0x1.fffffep-1f);
    }
    return x;
  }
};

}  // namespace metrolux
