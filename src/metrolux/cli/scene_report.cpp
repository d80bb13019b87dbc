// `metrolux info`'s description of a scene (scene_report.h), shared with the Python module.
#include "metrolux/cli/scene_report.h"

#include "metrolux/cli/render_run.h"

#include "metrolux/io/stats.h"
#include "metrolux/render/framing.h"
#include "metrolux/solver/solver_memory.h"
#include "metrolux/util/memory_budget.h"
#include "metrolux/world/memory_footprint.h"

#include <cmath>

namespace metrolux::cli {
namespace {

nlohmann::json rgb_json(Rgb c) { return nlohmann::json::array({c.r, c.g, c.b}); }
nlohmann::json vec_json(Vec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }

}  // namespace

SceneReport describe_scene(Scene scene, const RunSettings& e) {
  SceneReport r;
  r.summary = summarize(scene);
  r.camera = scene.has_camera ? scene.camera : frame_scene_camera(scene.mesh, 512, 512).camera;
  r.has_camera = scene.has_camera;
  r.triangles_per_material.assign(scene.materials.size(), 0);
  for (uint32_t id : scene.mesh.material_ids) ++r.triangles_per_material[id];
  r.materials = scene.materials;
  // The world as render builds it (automatic patches with their pilot or tessellation, BVH, open
  // areas): its patches are counted and its memory measured, not guessed.
  r.auto_patches = e.auto_patches;
  r.rays = e.solver.rays;
  const PatchWorld built = build_patch_world(std::move(scene), e, e.auto_patches, e.solver_options(), nullptr, false);
  r.auto_stats = built.auto_stats;
  const World& world = *built.world;
  r.patches = world.patch_count();
  r.duplicates_dropped = world.duplicates_dropped();  // coincident repeats (drop_duplicate_triangles)
  r.solver_bytes_per_patch = solver_bytes_per_patch(world);
  r.memory = memory_footprint(world, r.solver_bytes_per_patch);
  return r;
}

nlohmann::json scene_report_json(const SceneReport& r, const std::string& spec) {
  nlohmann::json j;
  j["scene"] = spec;
  j["triangles"] = r.summary.triangles;
  j["vertices"] = r.summary.vertices;
  j["patches"] = r.patches;
  if (r.auto_patches)
    j["auto_patches"] = {{"budget", r.auto_stats.budget_patches},
                         {"rays", r.rays},
                         {"pilot_patches", r.auto_stats.initial_patches},
                         {"refined", r.auto_stats.marked}};
  j["duplicates_dropped"] = r.duplicates_dropped;
  j["bounds"] = {{"min", vec_json(r.summary.bounds.lo)}, {"max", vec_json(r.summary.bounds.hi)}};
  j["area"] = r.summary.area;
  nlohmann::json mats = nlohmann::json::array();
  for (size_t i = 0; i < r.materials.size(); ++i) {
    const Material& m = r.materials[i];
    mats.push_back({{"name", m.name},
                    {"kd", rgb_json(m.kd)},
                    {"ks", rgb_json(m.ks)},
                    {"n", m.exponent},
                    {"Le", rgb_json(m.Le)},
                    {"two_sided_emission", m.two_sided_emission},
                    {"triangles", r.triangles_per_material[i]}});
  }
  j["materials"] = mats;
  j["emitters"] = {{"triangles", r.summary.emissive_triangles},
                   {"power", rgb_json(r.summary.emitted_power)},
                   {"power_luminance", luminance(r.summary.emitted_power)}};
  j["solver_bytes_per_patch"] = r.solver_bytes_per_patch;
  j["solver_bytes"] = r.memory.parts.back().bytes;
  j["bytes_per_patch"] = std::round(r.memory.bytes_per_patch());
  j["memory"] = memory_to_json(r.memory, peak_rss_bytes());
  const Camera& c = r.camera;
  j["camera"] = {{"from_scene", r.has_camera}, {"eye", vec_json(c.eye)}, {"target", vec_json(c.target)},
                 {"up", vec_json(c.up)},       {"fov", c.fov_y_deg},     {"width", c.width},
                 {"height", c.height}};
  return j;
}

}  // namespace metrolux::cli
