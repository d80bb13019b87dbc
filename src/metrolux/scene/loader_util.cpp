#include "metrolux/scene/loader_util.h"

#include "metrolux/util/error.h"
#include "metrolux/util/input_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

namespace metrolux {

void require_readable_file(const std::string& path, const std::string& what) { check_input_file(path, what); }

std::string read_file_bytes(const std::string& path, const std::string& what) { return read_input_file(path, what); }

void check_scene_camera(const Camera& cam, const std::string& file, const std::string& key) {
  auto finite = [](Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  const Vec3 view = cam.target - cam.eye;
  if (!finite(cam.eye) || !finite(cam.target) || !finite(cam.up))
    fail("{}: key '{}': the camera's eye, target or up is not finite", file, key);
  if (!finite(view) || !std::isfinite(length(view)))
    fail(
        "{}: key '{}': the camera's eye and target are too far apart (overflow: target - eye is not finite as a "
        "float)",
        file, key);
  if (!(length(view) > 0)) fail("{}: key '{}': the camera's eye and target are the same point", file, key);
  if (!(length(cam.up) > 0) || !(length(cross(normalize(view), normalize(cam.up))) >= 1e-4f))
    fail("{}: key '{}': the camera's up is zero or parallel to the view direction", file, key);
  if (!Camera::kSizeRange.contains(cam.width) || !Camera::kSizeRange.contains(cam.height))
    fail("{}: key '{}': the camera's size {}x{} is unusable (each side must be in {})", file, key, cam.width,
         cam.height, Camera::kSizeRange.text());
  if (!Camera::kFovRange.contains(cam.fov_y_deg))
    fail("{}: key '{}': the camera's vertical field of view {} degrees is unusable (must be in {})", file, key,
         cam.fov_y_deg, Camera::kFovRange.text());
}

std::string resolve_relative(const std::string& base_file, const std::string& relative) {
  std::filesystem::path rel(relative);
  if (rel.is_absolute()) return relative;
  return (std::filesystem::path(base_file).parent_path() / rel).lexically_normal().string();
}

Material default_material(const std::string& name) {
  Material m;
  m.name = name;
  m.kd = Rgb(kDefaultGrey);
  return m;
}

}  // namespace metrolux
