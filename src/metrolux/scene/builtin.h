#pragma once
// Built-in scenes generated in code (no file needed): cornell (default), room, furnace, and
// the analytic enclosures the solver tests use.
#include "metrolux/scene/scene.h"

#include <string>
#include <vector>

namespace metrolux {

std::vector<std::string> builtin_scene_names();
bool is_builtin_scene(const std::string& name);
// Throws metrolux::Error listing the known names if `name` is not one of them.
Scene make_builtin_scene(const std::string& name);

}  // namespace metrolux
