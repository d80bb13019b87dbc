#pragma once
// Named conductors: complex index of refraction eta + i k at the red, green and blue primaries,
// under the names Tungsten and Mitsuba use ("Cu", "Au", "Ag", "Al", "Cr", "VN", ...). The
// values are the measured optical constants (Palik; the RGB reduction Tungsten tabulates).
#include "metrolux/math/vec.h"

#include <optional>
#include <string>
#include <string_view>

namespace metrolux {

struct ComplexIor {
  Rgb eta, k;
};

// The named conductor's index, or nullopt if the name is not in the table (a "_palik" suffix is
// accepted and ignored).
std::optional<ComplexIor> named_conductor(std::string_view name);
// The table's names, comma separated (for messages).
std::string named_conductor_list();

}  // namespace metrolux
