#pragma once
// PCG32 (O'Neill 2014, pcg_basic): small, fast, statistically good, and — what matters here —
// cheap to seed into independent streams. Chain k of a run seeded s uses Rng(s, k), so results
// depend on the seed and the chain count only, never on thread scheduling.
#include <cstdint>

namespace metrolux {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0x853c49e6748fea9bULL, uint64_t stream = 0xda3e39cb94b95bdbULL) {
    state_ = 0u;
    inc_ = (stream << 1u) | 1u;
    next_u32();
    state_ += seed;
    next_u32();
  }

  uint32_t next_u32() {
    uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    auto xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    auto rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31u));
  }

  // Uniform float in [0, 1), never 1.
  float uniform() { return static_cast<float>(next_u32() >> 8) * 0x1p-24f; }
  // Uniform double in [0, 1) with 53 random bits.
  double uniform_double() {
    uint64_t hi = next_u32() >> 5, lo = next_u32() >> 6;
    return static_cast<double>((hi << 26) | lo) * 0x1p-53;
  }
  // Uniform integer in [0, n), n > 0 (Lemire's nearly-divisionless, unbiased).
  uint32_t uniform_int(uint32_t n) {
    uint64_t m = uint64_t(next_u32()) * n;
    auto l = static_cast<uint32_t>(m);
    if (l < n) {
      uint32_t t = (0u - n) % n;
      while (l < t) {
        m = uint64_t(next_u32()) * n;
        l = static_cast<uint32_t>(m);
      }
    }
    return static_cast<uint32_t>(m >> 32);
  }

 private:
  uint64_t state_, inc_;
};

}  // namespace metrolux
