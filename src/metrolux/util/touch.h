#pragma once
// Loads a value now without using it, for data only reachable by value (the open-area fractions,
// world/open_area.h): the load overlaps the batch's other misses the way a prefetch would.
namespace metrolux {

inline void touch(float v) { asm volatile("" : : "g"(v)); }

}  // namespace metrolux
