// `metrolux info SCENE [--patches auto|N] [--rays N] [--json]`: what a scene holds and what solving
// it costs, on the patches render would solve it on (--patches auto, the default, runs the same
// pilot solve as render: cli/scene_report.h describe_scene, solver/auto_patches.h).
#include "metrolux/cli/common.h"
#include "metrolux/cli/scene_report.h"
#include "metrolux/cli/settings.h"
#include "metrolux/render/framing.h"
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

std::string rgb_text(Rgb c) { return fmt::format("({:.4g}, {:.4g}, {:.4g})", c.r, c.g, c.b); }

int run_info(const InfoArgs& a) {
  if (a.json) log::set_level(log::Level::quiet);
  Scene scene = load_scene(a.scene);
  RunSettings e = a.settings;  // the scene's settings below the command line, as render does
  apply_scene_settings(e, scene.settings, a.binding);
  const long long target_patches = e.tessellation.target_patches;
  const SceneReport r = describe_scene(std::move(scene), e);
  if (a.json) {
    std::printf("%s\n", scene_report_json(r, a.scene).dump(2).c_str());
    return 0;
  }
  const SceneSummary& summary = r.summary;
  const MemoryFootprint& memory = r.memory;
  const Camera& camera = r.camera;
  std::string out;
  out += fmt::format("scene       {}\n", a.scene);
  out += fmt::format("triangles   {}\n", summary.triangles);
  out += fmt::format("vertices    {}\n", summary.vertices);
  const std::string how = r.auto_patches ? fmt::format(" (auto: budget {} for {} rays, {} pilot patches, {} refined)",
                                                       r.auto_stats.budget_patches, r.rays,
                                                       r.auto_stats.initial_patches, r.auto_stats.marked)
                          : target_patches > 0 ? fmt::format(" (patches {})", target_patches)
                                               : std::string(" (the mesh as loaded)");
  out += fmt::format("patches     {}{}\n", r.patches, how);
  out += fmt::format("bounds      ({:.4g}, {:.4g}, {:.4g}) - ({:.4g}, {:.4g}, {:.4g})\n", summary.bounds.lo.x,
                     summary.bounds.lo.y, summary.bounds.lo.z, summary.bounds.hi.x, summary.bounds.hi.y,
                     summary.bounds.hi.z);
  out += fmt::format("area        {:.6g}\n", summary.area);
  out += fmt::format("materials   {}\n", r.materials.size());
  for (size_t i = 0; i < r.materials.size(); ++i) {
    const Material& m = r.materials[i];
    out += fmt::format("  {:<20} kd {} ks {} n {:g} Le {}{}  ({} triangles)\n", m.name.empty() ? "(unnamed)" : m.name,
                       rgb_text(m.kd), rgb_text(m.ks), m.exponent, rgb_text(m.Le),
                       m.two_sided_emission ? " two-sided" : "", r.triangles_per_material[i]);
  }
  out += fmt::format("emitters    {} triangles, power {} (luminance {:.6g})\n", summary.emissive_triangles,
                     rgb_text(summary.emitted_power), luminance(summary.emitted_power));
  out += fmt::format("memory      {:.0f} bytes per patch, {} for {} patches:", memory.bytes_per_patch(),
                     format_bytes(memory.total_bytes()), r.patches);
  for (const MemoryPart& p : memory.parts)
    out += fmt::format(" {} {:.1f}", p.name, r.patches > 0 ? static_cast<double>(p.bytes) / r.patches : 0.0);
  out += " (bytes per patch)\n";
  out += fmt::format(
      "camera      {} eye ({:.4g}, {:.4g}, {:.4g}) target ({:.4g}, {:.4g}, {:.4g}) up ({:.3g}, {:.3g}, "
      "{:.3g}) fov {:g} {}x{}\n",
      r.has_camera ? "scene" : "framed", camera.eye.x, camera.eye.y, camera.eye.z, camera.target.x, camera.target.y,
      camera.target.z, camera.up.x, camera.up.y, camera.up.z, camera.fov_y_deg, camera.width, camera.height);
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
