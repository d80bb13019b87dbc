#pragma once
// Exact position keys: vertices whose positions are bit-identical (with +0 and -0 the same)
// count as one point. Used to weld meshes that duplicate vertices per face (tessellation keeps
// such neighbours conforming; the smooth vertex radiance shares values across them).
#include "metrolux/math/vec.h"

#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace metrolux {

struct PositionKey {
  uint32_t x, y, z;
  bool operator==(const PositionKey&) const = default;
};

struct PositionKeyHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
    h ^= (k.y + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2));
    h ^= (k.z + 0x94D049BB133111EBull + (h << 6) + (h >> 2));
    return static_cast<size_t>(h * 0xBF58476D1CE4E5B9ull);
  }
};

// Adding +0.0f maps -0.0f to +0.0f and leaves every other value as it is.
inline PositionKey position_key(Vec3 p) {
  return {std::bit_cast<uint32_t>(p.x + 0.0f), std::bit_cast<uint32_t>(p.y + 0.0f),
          std::bit_cast<uint32_t>(p.z + 0.0f)};
}

// Per vertex, the first (lowest-index) vertex whose position has the same key: welded by sorting
// (12 bytes a vertex while it runs, no allocation per vertex, unlike a hash map of positions).
std::vector<uint32_t> weld_positions(const std::vector<Vec3>& positions);

}  // namespace metrolux
