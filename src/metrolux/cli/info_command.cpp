// `metrolux info SCENE [--patches auto|N] [--rays N] [--json]`: what a scene holds and what solving
// it costs, on the patches render would solve it on (--patches auto, the default, runs the same
// pilot solve as render: solver/auto_patches.h).
#include "metrolux/cli/common.h"
#include "metrolux/cli/settings.h"
#include "metrolux/render/framing.h"
#include "metrolux/solver/auto_patches.h"
#include "metrolux/scene/load.h"
#include "metrolux/io/stats.h"
#include "metrolux/solver/solver_memory.h"
#include "metrolux/util/log.h"
#include "metrolux/util/memory_budget.h"
#include "metrolux/world/memory_footprint.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <memory>

namespace metrolux::cli {
namespace {

struct InfoArgs {
  std::string scene;
  RunSettings settings;
  SettingsBinding binding;
  bool json = false;
};

nlohmann::json rgb_json(Rgb c) { return nlohmann::json::array({c.r, c.g, c.b}); }
nlohmann::json vec_json(Vec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }
std::string rgb_text(Rgb c) { return fmt::format("({:.4g}, {:.4g}, {:.4g})", c.r, c.g, c.b); }

int run_info(const InfoArgs& a) {
  if (a.json) log::set_level(log::Level::quiet);
  Scene scene = load_scene(a.scene);
  RunSettings e = a.settings;  // the scene's settings below the command line, as render does
  apply_scene_settings(e, scene.settings, a.binding);
  const long long target_patches = e.tessellation.target_patches;
  const SceneSummary summary = summarize(scene);
  const Camera camera = scene.has_camera ? scene.camera : frame_scene_camera(scene.mesh, 512, 512).camera;
  std::vector<size_t> triangles_per_material(scene.materials.size(), 0);
  for (uint32_t id : scene.mesh.material_ids) ++triangles_per_material[id];
  const std::vector<Material> materials = scene.materials;  // as loaded (the world may add a sky)
  const bool has_camera = scene.has_camera;
  // The world as render builds it (tessellation or automatic patches with their pilot, BVH, open
  // areas): its patches are counted and its memory measured, not guessed.
  AutoPatchStats auto_stats;
  const std::unique_ptr<World> world_ptr =
      e.auto_patches ? build_auto_patch_world(std::move(scene), e.solver_options(), {}, &auto_stats, nullptr, e.world_options())
                     : std::make_unique<World>(std::move(scene), e.world_options());
  const World& world = *world_ptr;
  const size_t patches = world.patch_count();
  const double bytes = solver_bytes_per_patch(world);
  const MemoryFootprint memory = memory_footprint(world, bytes);

  nlohmann::json j;
  j["scene"] = a.scene;
  j["triangles"] = summary.triangles;
  j["vertices"] = summary.vertices;
  j["patches"] = patches;
  if (e.auto_patches)
    j["auto_patches"] = {{"budget", auto_stats.budget_patches}, {"rays", e.solver.rays},
                         {"pilot_patches", auto_stats.initial_patches}, {"refined", auto_stats.marked}};
  j["duplicates_dropped"] = world.duplicates_dropped();  // coincident repeats (drop_duplicate_triangles)
  j["bounds"] = {{"min", vec_json(summary.bounds.lo)}, {"max", vec_json(summary.bounds.hi)}};
  j["area"] = summary.area;
  nlohmann::json mats = nlohmann::json::array();
  for (size_t i = 0; i < materials.size(); ++i) {
    const Material& m = materials[i];
    mats.push_back({{"name", m.name}, {"kd", rgb_json(m.kd)}, {"ks", rgb_json(m.ks)}, {"n", m.exponent},
                    {"Le", rgb_json(m.Le)}, {"two_sided_emission", m.two_sided_emission},
                    {"triangles", triangles_per_material[i]}});
  }
  j["materials"] = mats;
  j["emitters"] = {{"triangles", summary.emissive_triangles},
                   {"power", rgb_json(summary.emitted_power)},
                   {"power_luminance", luminance(summary.emitted_power)}};
  j["solver_bytes_per_patch"] = bytes;
  j["solver_bytes"] = memory.parts.back().bytes;
  j["bytes_per_patch"] = std::round(memory.bytes_per_patch());
  j["memory"] = memory_to_json(memory, peak_rss_bytes());
  j["camera"] = {{"from_scene", has_camera}, {"eye", vec_json(camera.eye)}, {"target", vec_json(camera.target)},
                 {"up", vec_json(camera.up)},      {"fov", camera.fov_y_deg},   {"width", camera.width},
                 {"height", camera.height}};
  if (a.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::string out;
  out += fmt::format("scene       {}\n", a.scene);
  out += fmt::format("triangles   {}\n", summary.triangles);
  out += fmt::format("vertices    {}\n", summary.vertices);
  const std::string how =
      e.auto_patches ? fmt::format(" (auto: budget {} for {} rays, {} pilot patches, {} refined)", auto_stats.budget_patches,
                                   e.solver.rays, auto_stats.initial_patches, auto_stats.marked)
      : target_patches > 0 ? fmt::format(" (patches {})", target_patches)
                           : std::string(" (the mesh as loaded)");
  out += fmt::format("patches     {}{}\n", patches, how);
  out += fmt::format("bounds      ({:.4g}, {:.4g}, {:.4g}) - ({:.4g}, {:.4g}, {:.4g})\n", summary.bounds.lo.x,
                     summary.bounds.lo.y, summary.bounds.lo.z, summary.bounds.hi.x, summary.bounds.hi.y,
                     summary.bounds.hi.z);
  out += fmt::format("area        {:.6g}\n", summary.area);
  out += fmt::format("materials   {}\n", materials.size());
  for (size_t i = 0; i < materials.size(); ++i) {
    const Material& m = materials[i];
    out += fmt::format("  {:<20} kd {} ks {} n {:g} Le {}{}  ({} triangles)\n", m.name.empty() ? "(unnamed)" : m.name,
                       rgb_text(m.kd), rgb_text(m.ks), m.exponent, rgb_text(m.Le),
                       m.two_sided_emission ? " two-sided" : "", triangles_per_material[i]);
  }
  out += fmt::format("emitters    {} triangles, power {} (luminance {:.6g})\n", summary.emissive_triangles,
                     rgb_text(summary.emitted_power), luminance(summary.emitted_power));
  out += fmt::format("memory      {:.0f} bytes per patch, {} for {} patches:", memory.bytes_per_patch(),
                     format_bytes(memory.total_bytes()), patches);
  for (const MemoryPart& p : memory.parts)
    out += fmt::format(" {} {:.1f}", p.name, patches > 0 ? static_cast<double>(p.bytes) / patches : 0.0);
  out += " (bytes per patch)\n";
  out += fmt::format("camera      {} eye ({:.4g}, {:.4g}, {:.4g}) target ({:.4g}, {:.4g}, {:.4g}) up ({:.3g}, {:.3g}, "
                     "{:.3g}) fov {:g} {}x{}\n",
                     has_camera ? "scene" : "framed", camera.eye.x, camera.eye.y, camera.eye.z, camera.target.x,
                     camera.target.y, camera.target.z, camera.up.x, camera.up.y, camera.up.z, camera.fov_y_deg,
                     camera.width, camera.height);
  std::fputs(out.c_str(), stdout);
  return 0;
}

}  // namespace

Command add_info_command(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand("info", "Describe a scene: geometry, materials, emitters, solver memory, camera");
  sub->add_option("scene", args->scene, "Built-in scene name, mesh file or JSON scene")->required();
  args->binding = bind_settings(*sub, args->settings, kInfoKeys);
  sub->add_flag("--json", args->json, "Print JSON instead of text");
  return {sub, [args] { return run_info(*args); }};
}

}  // namespace metrolux::cli
