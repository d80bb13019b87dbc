#pragma once
// The scene model every loader produces and every solver consumes: one merged world-space
// triangle mesh, its materials, a camera, and render settings a scene file may carry.
#include "metrolux/geometry/mesh.h"
#include "metrolux/material/material.h"
#include "metrolux/scene/camera.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace metrolux {

// Run settings a scene carries: a JSON scene's "render" block, or a built-in scene's suggested
// tessellation. Keys are those of the settings table (cli/settings.h), which checks their types
// and ranges (naming `file` and the key "render.<key>") and applies them below the command
// line's explicit options, the same way in every command.
struct SceneSettings {
  nlohmann::json values = nlohmann::json::object();
  std::string file;  // the scene file (or built-in name) the values come from
};

struct Scene {
  std::string name;         // built-in name or file path
  TriangleMesh mesh;
  std::vector<Material> materials;
  // The decoded textures the materials' TextureRefs index (texture/texture.h).
  TextureSet textures;
  Camera camera;
  bool has_camera = false;  // false: the CLI frames the scene with frame_camera()
  SceneSettings settings;
  // A uniform environment of this radiance (--sky, JSON "sky"); made into emitting geometry by
  // add_sky_enclosure (scene/lights.h) when the world is built.
  std::optional<Rgb> sky;
  // Materials whose triangles tessellation never subdivides (the sky enclosure).
  std::vector<uint32_t> unsplit_materials;

  const Material& material_of(size_t tri) const { return materials[mesh.material_ids[tri]]; }
};

// A camera looking at the bounds from the front (+z side, looking along -z), fov 40 degrees,
// placed so that the bounding sphere fits the vertical field of view.
Camera frame_camera(const Bounds& bounds, int width, int height);

// Summary used by `metrolux info` and the loader tests.
struct SceneSummary {
  size_t triangles = 0, vertices = 0, materials = 0, emissive_triangles = 0;
  Bounds bounds;
  double area = 0;
  Rgb emitted_power{0};  // sum over emitting sides of pi * A * Le (scene units)
};
SceneSummary summarize(const Scene& scene);

}  // namespace metrolux
