#include "metrolux/cli/light_options.h"

#include "metrolux/cli/common.h"
#include "metrolux/image/image.h"
#include "metrolux/scene/lights.h"
#include "metrolux/util/path.h"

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
  const bool sky_is_file = !sky.empty() && sky.find_first_not_of("0123456789.,;+-eE ") != std::string::npos;
  if (sky_is_file) {
    const std::string ext = lower_extension(sky);
    if (ext != ".exr" && ext != ".hdr" && ext != ".pfm")
      usage_fail(
          "--sky '{}': expected R,G,B (radiance), one grey value, or an equirectangular image file "
          ".exr, .hdr or .pfm",
          sky);
    try {
      scene.sky_image = std::make_shared<const Image>(read_image(sky));
    } catch (const Error& e) {
      usage_fail("--sky: {}", e.what());
    }
    scene.sky_image_name = sky;
    scene.sky.reset();
  } else if (!sky.empty()) {
    auto v = parse_floats(sky, "--sky");
    if (v.size() == 1) v = {v[0], v[0], v[0]};
    if (v.size() != 3) usage_fail("--sky: expected R,G,B (three radiance values) or one grey value (got '{}')", sky);
    if (v[0] < 0 || v[1] < 0 || v[2] < 0 || !(std::max({v[0], v[1], v[2]}) > 0))
      usage_fail("--sky: the radiance must be >= 0 and not all zero (got '{}')", sky);
    scene.sky = Rgb{v[0], v[1], v[2]};
    scene.sky_image.reset();
  }
  for (size_t i = 0; i < lights.size(); ++i) {
    const std::string option = fmt::format("--light[{}]", i);
    if (lights[i].rfind("point:", 0) == 0 || lights[i].rfind("spot:", 0) == 0) {
      scene.point_lights.push_back(parse_point_light(lights[i], option));
      continue;
    }
    const auto v = parse_floats(lights[i], "--light");
    if (v.size() != 12)
      usage_fail(
          "--light '{}': expected 12 numbers CX,CY,CZ,E1X,E1Y,E1Z,E2X,E2Y,E2Z,R,G,B (corner, two edges, "
          "radiance), got {}",
          lights[i], v.size());
    if (v[9] < 0 || v[10] < 0 || v[11] < 0 || !(std::max({v[9], v[10], v[11]}) > 0))
      usage_fail("--light '{}': the radiance R,G,B must be >= 0 and not all zero", lights[i]);
    try {
      add_quad_light(scene, {v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {v[6], v[7], v[8]}, {v[9], v[10], v[11]}, option);
    } catch (const Error& e) {
      usage_fail("--light '{}': {}", lights[i], e.what());
    }
  }
}

PointLight parse_point_light(const std::string& text, const std::string& name) {
  const bool spot = text.rfind("spot:", 0) == 0;
  const std::string body = text.substr(spot ? 5 : 6);
  const auto v = parse_floats(body, "--light");
  PointLight light;
  light.name = name;
  light.spot = spot;
  if (!spot) {
    if (v.size() != 6 && v.size() != 4)
      usage_fail(
          "--light '{}': expected point:X,Y,Z,R,G,B (position, intensity in W/sr) or point:X,Y,Z,I, got {} numbers",
          text, v.size());
    light.position = {v[0], v[1], v[2]};
    light.intensity = v.size() == 4 ? Rgb{v[3]} : Rgb{v[3], v[4], v[5]};
  } else {
    if (v.size() != 10 && v.size() != 11)
      usage_fail(
          "--light '{}': expected spot:X,Y,Z,DX,DY,DZ,R,G,B,OUTER[,INNER] (position, direction, intensity in "
          "W/sr, cone half-angles in degrees), got {} numbers",
          text, v.size());
    light.position = {v[0], v[1], v[2]};
    light.axis = {v[3], v[4], v[5]};
    light.intensity = Rgb{v[6], v[7], v[8]};
    light.outer_deg = v[9];
    light.inner_deg = v.size() == 11 ? v[10] : 0.0f;
  }
  try {
    check_point_light(light);
  } catch (const Error& e) {
    usage_fail("--light '{}': {}", text, e.what());
  }
  return light;
}

Sun parse_sun(const std::string& text, const std::string& option) {
  const auto v = parse_floats(text, option);
  if (v.size() != 4 && v.size() != 5 && v.size() != 6 && v.size() != 7)
    usage_fail(
        "{} '{}': expected DX,DY,DZ,R,G,B[,DEG] (direction toward the sun, irradiance, angular diameter "
        "in degrees) or DX,DY,DZ,E[,DEG], got {} numbers",
        option, text, v.size());
  Sun sun;
  sun.toward = Vec3{v[0], v[1], v[2]};
  if (!(length(sun.toward) > 0)) usage_fail("{} '{}': the direction toward the sun is zero", option, text);
  const bool grey = v.size() <= 5;
  sun.irradiance = grey ? Rgb{v[3]} : Rgb{v[3], v[4], v[5]};
  if (sun.irradiance.r < 0 || sun.irradiance.g < 0 || sun.irradiance.b < 0 || !(max_component(sun.irradiance) > 0))
    usage_fail("{} '{}': the irradiance must be >= 0 and not all zero", option, text);
  const size_t deg = grey ? 4 : 6;
  if (v.size() > deg) sun.diameter_deg = v[deg];
  if (!(sun.diameter_deg > 0 && sun.diameter_deg <= 90))
    usage_fail("{} '{}': the angular diameter must be in (0, 90] degrees (got {})", option, text, sun.diameter_deg);
  return sun;
}

void apply_sky_settings(Scene& scene, const RunSettings& settings) {
  // Away from their defaults only: a JSON scene's sky object may set them too.
  if (settings.sky_rotate != 0) scene.sky_rotate_deg = settings.sky_rotate;
  if (settings.sky_scale != 1) scene.sky_scale = settings.sky_scale;
  if (!settings.sun.empty()) scene.sun = parse_sun(settings.sun);
  if (!settings.portal.empty()) {
    const auto v = parse_floats(settings.portal, "--portal");
    try {
      scene.portals = portals_from_numbers(v, "--portal");
    } catch (const Error& e) {
      usage_fail("{} (in '{}')", e.what(), settings.portal);
    }
  }
  if (settings.portal_fallback != 0) scene.portal_fallback = settings.portal_fallback;
}

}  // namespace metrolux::cli
