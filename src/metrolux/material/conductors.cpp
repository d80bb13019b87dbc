// The table of named conductors (material/conductors.h).
#include "metrolux/material/conductors.h"

#include <array>

namespace metrolux {
namespace {
struct Named {
  std::string_view name;
  ComplexIor ior;
};
// RGB optical constants (eta; k).
constexpr std::array<Named, 16> kConductors{{
    {"Ag", {{0.1553f, 0.1167f, 0.1384f}, {4.8283f, 3.1222f, 2.1470f}}},
    {"Al", {{1.6575f, 0.8804f, 0.5212f}, {9.2239f, 6.2695f, 4.8370f}}},
    {"Au", {{0.1431f, 0.3750f, 1.4425f}, {3.9832f, 2.3857f, 1.6032f}}},
    {"Cr", {{4.3697f, 2.9167f, 1.6547f}, {5.2064f, 4.2314f, 3.7549f}}},
    {"Cu", {{0.2004f, 0.9240f, 1.1022f}, {3.9129f, 2.4528f, 2.1422f}}},
    {"Hg", {{2.3989f, 1.4400f, 0.9096f}, {6.3276f, 4.3719f, 3.4218f}}},
    {"Ir", {{3.0864f, 2.0822f, 1.6179f}, {5.5922f, 4.0672f, 3.2673f}}},
    {"Li", {{0.2658f, 0.1956f, 0.2209f}, {3.5402f, 2.3111f, 1.6686f}}},
    {"Mo", {{4.4837f, 3.5255f, 2.7761f}, {4.1111f, 3.4209f, 3.1506f}}},
    {"Ni", {{2.3673f, 1.6634f, 1.4671f}, {4.4988f, 3.0502f, 2.3454f}}},
    {"Rh", {{2.5858f, 1.8602f, 1.5544f}, {6.7823f, 4.7030f, 3.9761f}}},
    {"Ta", {{2.0626f, 2.3931f, 2.6281f}, {2.4080f, 1.7414f, 1.9470f}}},
    {"TiN", {{1.6485f, 1.1504f, 1.3798f}, {3.3685f, 1.9435f, 1.1020f}}},
    {"V", {{4.2775f, 3.5132f, 2.7611f}, {3.4912f, 2.8894f, 3.1117f}}},
    {"VN", {{2.8656f, 2.1192f, 1.9401f}, {3.0323f, 2.0561f, 1.6163f}}},
    {"W", {{4.3707f, 3.3003f, 2.9983f}, {3.5007f, 2.6049f, 2.2732f}}},
}};
}  // namespace

std::optional<ComplexIor> named_conductor(std::string_view name) {
  if (name.ends_with("_palik")) name.remove_suffix(6);
  for (const Named& c : kConductors)
    if (c.name == name) return c.ior;
  return std::nullopt;
}

std::string named_conductor_list() {
  std::string s;
  for (const Named& c : kConductors) {
    if (!s.empty()) s += ", ";
    s += c.name;
  }
  return s;
}

}  // namespace metrolux
