#pragma once
// Population count of a 64-bit word, inline and portable. std::popcount compiles to a call of
// libgcc's __popcountdi2 when the build targets x86-64 without -mpopcnt (as Metrolux's does, to
// stay portable); this SWAR count is a dozen inline instructions, which per-ray lookups (the
// glossy index, solver/radiance_state.h) cannot afford to pay a call for.
#include <cstdint>

namespace metrolux {

// The number of set bits of x.
constexpr unsigned bit_count(uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ULL);
  x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
  x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0FULL;
  return static_cast<unsigned>((x * 0x0101010101010101ULL) >> 56);
}

static_assert(bit_count(0) == 0 && bit_count(~uint64_t{0}) == 64 && bit_count(0x8000000000000001ULL) == 2);

}  // namespace metrolux
