#pragma once
// The scene model every loader produces and every solver consumes: one merged world-space
// triangle mesh, its materials, a camera, and render settings a scene file may carry.
#include "metrolux/geometry/mesh.h"
#include "metrolux/material/material.h"
#include "metrolux/scene/camera.h"
#include "metrolux/scene/environment.h"
#include "metrolux/scene/point_light.h"
#include "metrolux/scene/portal.h"

#include <nlohmann/json.hpp>

#include <memory>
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
  std::string name;  // built-in name or file path
  TriangleMesh mesh;
  std::vector<Material> materials;
  // The decoded textures the materials' TextureRefs index (texture/texture.h).
  TextureSet textures;
  Camera camera;
  bool has_camera = false;  // false: the CLI frames the scene with frame_camera()
  SceneSettings settings;
  // The sky, made into an Environment (scene/environment.h) and an enclosure of emitting
  // geometry by add_sky_enclosure (scene/lights.h) when the world is built:
  //   sky        a uniform radiance (--sky R,G,B, JSON "sky": rgb);
  //   sky_image  an equirectangular HDR image instead (--sky FILE, JSON "sky": {"file": ...}),
  //              turned by sky_rotate_deg about +Y; both scaled by sky_scale;
  //   sun        a sun (--sun, JSON "sun", glTF directional lights), alone or with either sky.
  std::optional<Rgb> sky;
  std::shared_ptr<const Image> sky_image;
  std::string sky_image_name;  // its file, for messages
  float sky_rotate_deg = 0, sky_scale = 1;
  std::optional<Sun> sun;
  // Set by add_sky_enclosure: the environment the enclosure emits (docs/DESIGN.md §2.6), the
  // enclosure's material, and a sphere (centre, radius) that holds all other geometry and lies
  // inside the enclosure: a ray from inside it toward the sky meets nothing but the enclosure
  // beyond it.
  std::shared_ptr<const Environment> environment;
  uint32_t sky_material = UINT32_MAX;
  Vec3 sky_center{0, 0, 0};
  float sky_clear_radius = 0;
  bool has_sky() const { return sky || sky_image || sun; }
  // Point and spot lights (--light point:..., spot:..., JSON "emitters", glTF
  // KHR_lights_punctual; scene/point_light.h, docs/DESIGN.md §2.7).
  std::vector<PointLight> point_lights;
  // Sky portals (--portal, JSON "portals"; scene/portal.h, docs/DESIGN.md §2.9): the openings the
  // environment's light enters by. portal_fallback: the share of the sky's solver rays still shot
  // from the whole enclosure (0: the portals are the only openings to the environment).
  std::vector<Portal> portals;
  float portal_fallback = 0;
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
