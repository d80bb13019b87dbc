#pragma once
// File-name helpers shared by the loaders, the image writers and the command line.
#include <string>

namespace metrolux {

// Lower-case extension including the dot (".exr", ".obj"), or "" if the file name has none.
std::string lower_extension(const std::string& path);

}  // namespace metrolux
