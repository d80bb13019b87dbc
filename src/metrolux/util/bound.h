#pragma once
// The range of a setting: a closed or half-open interval [lo, hi], (lo, hi], ... . A settings
// type (SolverOptions, ImagePassOptions, ...) names its limits with these, the command line's
// validators and the scene-file checks read the same constants (cli/settings.h), and every
// message prints the real limit.
#include "metrolux/util/error.h"

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <type_traits>

namespace metrolux {

template <typename T>
struct Bound {
  T lo{}, hi{};
  bool lo_open = false, hi_open = false;

  constexpr bool contains(T v) const {
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(v)) return false;
    }
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  // "[1, 4096]", "(0, 1]".
  std::string text() const { return fmt::format("{}{}, {}{}", lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']'); }
};

// Throws metrolux::Error "<key> must be in <bound> (got <value>)" if value is outside.
template <typename T>
void check_bound(const char* key, T value, const Bound<T>& bound) {
  if (!bound.contains(value)) fail("{} must be in {} (got {})", key, bound.text(), value);
}

}  // namespace metrolux
