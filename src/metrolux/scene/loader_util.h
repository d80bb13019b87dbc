#pragma once
// Small helpers shared by the scene loaders: file checks, extensions, default material.
#include "metrolux/material/material.h"
#include "metrolux/util/path.h"  // lower_extension

#include <string>

namespace metrolux {

// Throws Error "<path>: <what> not found" / "... is a directory" / "... is a FIFO ..." / "...
// cannot be read" unless `path` names a readable regular file within the input limit
// (util/input_file.h: check_input_file).
void require_readable_file(const std::string& path, const std::string& what = "file");
// The whole file as bytes, read without blocking and capped (util/input_file.h:
// read_input_file); throws Error naming the file if it cannot be read.
std::string read_file_bytes(const std::string& path, const std::string& what = "file");
// `relative` resolved against the directory containing `base_file` (absolute paths unchanged).
std::string resolve_relative(const std::string& base_file, const std::string& relative);

// Reflectance used for geometry that carries no material (PLY, OBJ faces without usemtl, glTF
// primitives without material): diffuse grey kd = 0.75.
inline constexpr float kDefaultGrey = 0.75f;
Material default_material(const std::string& name = "default");

}  // namespace metrolux
