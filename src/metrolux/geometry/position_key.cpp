#include "metrolux/geometry/position_key.h"

#include <algorithm>
#include <numeric>
#include <tuple>

namespace metrolux {

std::vector<uint32_t> weld_positions(const std::vector<Vec3>& positions) {
  const size_t nv = positions.size();
  std::vector<uint32_t> order(nv);
  std::iota(order.begin(), order.end(), 0u);
  auto key = [&](uint32_t v) {
    const PositionKey k = position_key(positions[v]);
    return std::tuple(k.x, k.y, k.z, v);
  };
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
  std::vector<uint32_t> canon(nv);
  for (size_t i = 0; i < nv;) {
    const PositionKey k = position_key(positions[order[i]]);
    size_t j = i;
    while (j < nv && position_key(positions[order[j]]) == k) canon[order[j++]] = order[i];
    i = j;
  }
  return canon;
}

}  // namespace metrolux
