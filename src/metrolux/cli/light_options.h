#pragma once
// The command line's light sources (`render --sky R,G,B`, `render --light ...`, repeatable),
// applied to a loaded scene through scene/lights.h.
#include "metrolux/cli/settings.h"
#include "metrolux/scene/scene.h"

#include <string>
#include <vector>

namespace metrolux::cli {

// --sky "R,G,B" (or one number for grey) sets scene.sky (overriding a JSON scene's "sky"); a
// --sky that is not numbers is an equirectangular image file (.exr, .hdr, .pfm; scene/
// environment.h), read now into scene.sky_image (an unreadable file: UsageError naming --sky);
// each --light "CX,CY,CZ,E1X,E1Y,E1Z,E2X,E2Y,E2Z,R,G,B" (commas or semicolons) appends a quad
// emitter named "--light[i]" emitting toward E1 x E2, or a point or spot light (below). Throws UsageError naming the
// option on a malformed value, negative radiance or a degenerate quad. Empty arguments change nothing.
void apply_light_options(Scene& scene, const std::string& sky, const std::vector<std::string>& lights);

// The settings table's sky rows (cli/settings.h): sky_rotate and sky_scale onto the scene's sky
// (when set away from their defaults), and sun "DX,DY,DZ,R,G,B[,DEG]" (or "DX,DY,DZ,E[,DEG]",
// a grey irradiance) as scene.sun. Throws UsageError naming --sun for a malformed sun.
void apply_sky_settings(Scene& scene, const RunSettings& settings);

// A --light point:X,Y,Z,R,G,B (or point:X,Y,Z,I) or spot:X,Y,Z,DX,DY,DZ,R,G,B,OUTER[,INNER]
// (scene/point_light.h; intensity in W/sr, cone half-angles in degrees) named `name`;
// UsageError naming --light if it is malformed. apply_light_options appends them to
// scene.point_lights.
PointLight parse_point_light(const std::string& text, const std::string& name);

// The sun of a --sun text (as above); UsageError naming `option` if it is malformed.
Sun parse_sun(const std::string& text, const std::string& option = "--sun");

}  // namespace metrolux::cli
