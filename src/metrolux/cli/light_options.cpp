#include "metrolux/cli/light_options.h"

#include "metrolux/cli/common.h"
#include "metrolux/scene/lights.h"

#include <cmath>

namespace metrolux::cli {

namespace {
std::vector<float> parse_floats(std::string text, const std::string& option) {
  for (char& ch : text)
    if (ch == ';') ch = ',';
  std::vector<float> out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    const std::string part = text.substr(start, comma - start);
    try {
      size_t used = 0;
      const float f = std::stof(part, &used);
      if (used != part.size() || !std::isfinite(f)) throw std::invalid_argument("bad");
      out.push_back(f);
    } catch (const std::exception&) {
      usage_fail("{}: '{}' is not a finite number (in '{}')", option, part, text);
    }
    start = comma + 1;
  }
  return out;
}
}  // namespace

void apply_light_options(Scene& scene, const std::string& sky, const std::vector<std::string>& lights) {
  if (!sky.empty()) {
    auto v = parse_floats(sky, "--sky");
    if (v.size() == 1) v = {v[0], v[0], v[0]};
    if (v.size() != 3) usage_fail("--sky: expected R,G,B (three radiance values) or one grey value (got '{}')", sky);
    if (v[0] < 0 || v[1] < 0 || v[2] < 0 || !(std::max({v[0], v[1], v[2]}) > 0))
      usage_fail("--sky: the radiance must be >= 0 and not all zero (got '{}')", sky);
    scene.sky = Rgb{v[0], v[1], v[2]};
  }
  for (size_t i = 0; i < lights.size(); ++i) {
    const std::string option = fmt::format("--light[{}]", i);
    const auto v = parse_floats(lights[i], "--light");
    if (v.size() != 12)
      usage_fail("--light '{}': expected 12 numbers CX,CY,CZ,E1X,E1Y,E1Z,E2X,E2Y,E2Z,R,G,B (corner, two edges, "
                 "radiance), got {}", lights[i], v.size());
    if (v[9] < 0 || v[10] < 0 || v[11] < 0 || !(std::max({v[9], v[10], v[11]}) > 0))
      usage_fail("--light '{}': the radiance R,G,B must be >= 0 and not all zero", lights[i]);
    try {
      add_quad_light(scene, {v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {v[6], v[7], v[8]}, {v[9], v[10], v[11]}, option);
    } catch (const Error& e) {
      usage_fail("--light '{}': {}", lights[i], e.what());
    }
  }
}

}  // namespace metrolux::cli
