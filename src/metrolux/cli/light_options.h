#pragma once
// The command line's light sources (`render --sky R,G,B`, `render --light ...`, repeatable),
// applied to a loaded scene through scene/lights.h.
#include "metrolux/scene/scene.h"

#include <string>
#include <vector>

namespace metrolux::cli {

// --sky "R,G,B" (or one number for grey) sets scene.sky (overriding a JSON scene's "sky");
// each --light "CX,CY,CZ,E1X,E1Y,E1Z,E2X,E2Y,E2Z,R,G,B" (commas or semicolons) appends a quad
// emitter named "--light[i]" emitting toward E1 x E2. Throws UsageError naming the option on a
// malformed value, negative radiance or a degenerate quad. Empty arguments change nothing.
void apply_light_options(Scene& scene, const std::string& sky, const std::vector<std::string>& lights);

}  // namespace metrolux::cli
