#pragma once
// Bytes a container holds (its capacity, not its size): what memory accounting counts
// (world/memory_footprint.h).
#include <cstddef>
#include <vector>

namespace metrolux {

template <class T, class A>
size_t capacity_bytes(const std::vector<T, A>& v) {
  return v.capacity() * sizeof(T);
}

}  // namespace metrolux
