#pragma once
// Small helpers shared by the scene loaders: file checks, extensions, default material.
#include "metrolux/material/material.h"
#include "metrolux/scene/camera.h"
#include "metrolux/util/bound.h"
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

// The Phong exponents a scene file may give: an MTL's Ns is clamped into it, a JSON exponent
// outside it is refused (3e38 would give NaN samples).
inline constexpr Bound<float> kExponentRange{0.0f, 10000.0f};

// Throws Error "<file>: key '<key>': <what is wrong>" unless a camera read from a scene file is
// usable: eye, target and up finite, target - eye finite and non-zero, up neither zero nor
// parallel to the view direction, width and height in Camera::kSizeRange, the vertical field of
// view in Camera::kFovRange.
void check_scene_camera(const Camera& cam, const std::string& file, const std::string& key);

}  // namespace metrolux
