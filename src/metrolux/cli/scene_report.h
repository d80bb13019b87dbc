#pragma once
// What `metrolux info` says about a scene, as a JSON object (`info --json`, and the Python
// module's Scene.info()). Keys:
//   scene, triangles, vertices, patches (as render makes them: --patches auto with its pilot solve
//   for `rays`, or tessellating as `e` says), auto_patches {budget, rays, pilot_patches, refined}
//   (with --patches auto only), duplicates_dropped,
//   bounds {min, max}, area, materials [{name, kd, ks, n, Le, two_sided_emission, triangles}],
//   emitters {triangles, power, power_luminance}, solver_bytes_per_patch, solver_bytes,
//   bytes_per_patch, memory (io/stats.h memory_to_json), camera {from_scene, eye, target, up,
//   fov, width, height} (the scene's, or the framing one at 512x512).
#include "metrolux/cli/settings.h"
#include "metrolux/scene/scene.h"
#include "metrolux/solver/auto_patches.h"
#include "metrolux/world/memory_footprint.h"

#include <nlohmann/json.hpp>

#include <string>

namespace metrolux::cli {

// The facts behind the report.
struct SceneReport {
  SceneSummary summary;             // of the scene as loaded
  std::vector<Material> materials;  // as loaded (the world may add a sky)
  std::vector<size_t> triangles_per_material;
  Camera camera;  // the scene's, or framed at 512x512
  bool has_camera = false;
  size_t patches = 0;         // as render makes them (below)
  bool auto_patches = false;  // --patches auto: a pilot solve for `rays` sized them
  AutoPatchStats auto_stats;
  long long rays = 0;
  size_t duplicates_dropped = 0;
  double solver_bytes_per_patch = 0;
  MemoryFootprint memory;  // of the world as built, with the solver estimate
};

// Builds the world of `scene` as render would (render_run.h build_patch_world: --patches auto's
// pilot and refinement, or the tessellation of `e`; BVH, open areas) to count its patches and
// measure its memory, and describes it.
SceneReport describe_scene(Scene scene, const RunSettings& e);
// The JSON object above; `spec` is the scene's name for the record.
nlohmann::json scene_report_json(const SceneReport& report, const std::string& spec);

}  // namespace metrolux::cli
