#pragma once
// Arithmetic that cannot wrap, for everything a file or an option says: offsets, strides,
// counts, indices and image sizes are added and multiplied with checked_add / checked_mul,
// narrowed with checked_cast, and every double that becomes a float (geometry, a camera, a
// radiance) is tested with finite_as_float. The *_or_fail forms throw metrolux::Error whose
// message says "overflow" and names `what` (the file and key).
#include "metrolux/util/error.h"

#include <cmath>
#include <concepts>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

namespace metrolux {

// a + b, or nullopt if it does not fit in T.
template <std::integral T>
constexpr std::optional<T> checked_add(T a, T b) {
  T r{};
  if (__builtin_add_overflow(a, b, &r)) return std::nullopt;
  return r;
}

// a * b, or nullopt if it does not fit in T.
template <std::integral T>
constexpr std::optional<T> checked_mul(T a, T b) {
  T r{};
  if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
  return r;
}

// v as To if To holds exactly that value: an integer in To's range, or a floating-point value
// that is finite, integral and in To's range; else nullopt.
template <std::integral To, class From>
constexpr std::optional<To> checked_cast(From v) {
  if constexpr (std::is_floating_point_v<From>) {
    if (!std::isfinite(v) || v != std::trunc(v)) return std::nullopt;
    // Compare in long double: To's limits are exact there for every To up to 64 bits.
    const long double x = v;
    if (x < static_cast<long double>(std::numeric_limits<To>::min()) ||
        x > static_cast<long double>(std::numeric_limits<To>::max()))
      return std::nullopt;
    return static_cast<To>(v);
  } else {
    static_assert(std::is_integral_v<From>);
    if (!std::in_range<To>(v)) return std::nullopt;
    return static_cast<To>(v);
  }
}

// True if v rounds to a finite float (1e39 is finite as a double, infinite as a float; NaN is
// not finite).
constexpr bool finite_as_float(double v) {
  return std::isfinite(v) && std::abs(v) <= static_cast<double>(std::numeric_limits<float>::max());
}

template <std::integral T>
T add_or_fail(T a, T b, const std::string& what) {
  if (auto r = checked_add(a, b)) return *r;
  fail("{}: overflow ({} + {} does not fit in {} bits)", what, a, b, std::numeric_limits<T>::digits);
}

template <std::integral T>
T mul_or_fail(T a, T b, const std::string& what) {
  if (auto r = checked_mul(a, b)) return *r;
  fail("{}: overflow ({} x {} does not fit in {} bits)", what, a, b, std::numeric_limits<T>::digits);
}

// v as To; throws "<what>: <v> is out of range (overflow: must be an integer in [min, max])".
template <std::integral To, class From>
To cast_or_fail(From v, const std::string& what) {
  if (auto r = checked_cast<To>(v)) return *r;
  fail("{}: {} is out of range (overflow: must be an integer in [{}, {}])", what, v, std::numeric_limits<To>::min(),
       std::numeric_limits<To>::max());
}

// v as a float; throws "<what>: <v> is not finite as a 32-bit float (overflow ...)".
inline float float_or_fail(double v, const std::string& what) {
  if (finite_as_float(v)) return static_cast<float>(v);
  if (std::isnan(v)) fail("{}: the value is not a number (NaN)", what);
  fail("{}: {} is not finite as a 32-bit float (overflow: |value| must be at most {:g})", what, v,
       static_cast<double>(std::numeric_limits<float>::max()));
}

}  // namespace metrolux
